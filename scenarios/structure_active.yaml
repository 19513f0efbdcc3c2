# Active image-based modeling of the house in the structure scene (thesis ch. 6, `mavis model`):
# 72 images on an 11 m circle at 5 m height looking at the house, then up to five rounds of
# reconstruct (known poses, linear mesh MVS, Poisson) -> coverage -> next-best views planned
# plane by plane from high to low -> capture. 640x368 colour images (f = 320 px).
name: structure_active
scene_seed: 1
initial_views: 72
circle_radius_m: 11.0
circle_height_m: 5.0
look_at: [0.0, 0.0, 1.5]
max_iterations: 5
views_per_iteration: 8
min_coverage_gain: 0.01
region_half_size_m: 7.0
tau_m: 0.05
selection: reconstructability
