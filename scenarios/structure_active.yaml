# Active image-based modeling of the house in the structure scene (thesis ch. 6, `mavis model`):
# 64 images on a 12.5 m circle at 5 m height looking at the house, then up to five rounds of
# reconstruct (known poses, linear mesh MVS, Poisson) -> coverage -> next-best views planned
# plane by plane from high to low -> capture. 640x368 colour images (f = 320 px). At most
# 64 + 5 x 8 = 104 images (the issue's budget: 110).
name: structure_active
scene_seed: 1
initial_views: 64
circle_radius_m: 12.5
circle_height_m: 5.0
# The house (8 x 6 m, roof to 5.6 m) and the gate 9 m east of it: the circle, the region of
# interest and the Poisson crop are centred between them.
look_at: [2.5, 0.0, 1.5]
max_iterations: 5
views_per_iteration: 8
min_coverage_gain: 0.01
region_half_size_m: 8.5
region_half_size_y_m: 6.0
tau_m: 0.05
# Poisson's surface is trimmed where it lies more than 2 tau from the fused points, not by a
# density quantile: a quantile is relative, so dense new views of the roof would trim the walls.
poisson_density_quantile: 0.0
surface_max_distance_m: 0.1
selection: reconstructability
