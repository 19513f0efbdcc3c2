#include "mavis/recon/constrained_delaunay.h"

#include <set>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include "mavis/base/errors.h"

namespace mavis::recon {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using FaceBaseInfo = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;
using FaceBase = CGAL::Constrained_triangulation_face_base_2<Kernel, FaceBaseInfo>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
// Exact_predicates_tag: crossing constraints are split at (approximate) intersection points.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::Exact_predicates_tag>;
using Point = Cdt::Point;

}  // namespace

PlanarMesh BuildConstrainedDelaunay(const std::vector<Eigen::Vector2d>& points,
                                    const std::vector<std::pair<int, int>>& constraints) {
  PlanarMesh mesh;
  mesh.num_input_vertices = static_cast<int>(points.size());
  mesh.vertices = points;
  if (points.size() < 3) return mesh;

  Cdt cdt;
  std::vector<Cdt::Vertex_handle> handles(points.size());
  std::set<const void*> assigned;
  for (std::size_t i = 0; i < points.size(); ++i) {
    handles[i] = cdt.insert(Point(points[i].x(), points[i].y()));
    // A point on an existing vertex returns that vertex, which keeps its first index.
    if (assigned.insert(&*handles[i]).second) handles[i]->info() = static_cast<int>(i);
  }
  for (const auto& [a, b] : constraints) {
    MAVIS_CHECK(a >= 0 && b >= 0 && a < mesh.num_input_vertices && b < mesh.num_input_vertices);
    if (handles[a] == handles[b]) continue;
    cdt.insert_constraint(handles[a], handles[b]);
  }
  // Vertices created at constraint crossings carry the default info; give them new indices.
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
    const int info = v->info();
    const bool valid =
        info >= 0 && info < mesh.num_input_vertices && handles[info] == Cdt::Vertex_handle(v);
    if (!valid) {
      v->info() = static_cast<int>(mesh.vertices.size());
      mesh.vertices.emplace_back(v->point().x(), v->point().y());
    }
  }

  int face_index = 0;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    f->info() = face_index++;
    // CGAL orders faces counter-clockwise in a y-up frame, which is clockwise on screen; keep
    // the geometric (y-up) order, the consumers only need consistency.
    mesh.triangles.emplace_back(f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info());
  }
  for (auto e = cdt.finite_edges_begin(); e != cdt.finite_edges_end(); ++e) {
    const Cdt::Face_handle f = e->first;
    const int i = e->second;
    const bool constrained = cdt.is_constrained(*e);
    if (constrained) ++mesh.num_constraint_edges;
    const Cdt::Face_handle g = f->neighbor(i);
    if (cdt.is_infinite(f) || cdt.is_infinite(g)) continue;
    InteriorEdge edge;
    edge.v0 = f->vertex(Cdt::cw(i))->info();
    edge.v1 = f->vertex(Cdt::ccw(i))->info();
    edge.opposite0 = f->vertex(i)->info();
    edge.triangle0 = f->info();
    const int j = g->index(f);
    edge.opposite1 = g->vertex(j)->info();
    edge.triangle1 = g->info();
    edge.constrained = constrained;
    mesh.interior_edges.push_back(edge);
  }
  return mesh;
}

}  // namespace mavis::recon
