#include "samfov/render/mesh_builder.hpp"

#include <algorithm>
#include <cmath>

namespace samfov::render_detail {

void MeshData::addVertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double s, double t) {
  const float v[8] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                      static_cast<float>(p.z()), static_cast<float>(n.x()),
                      static_cast<float>(n.y()), static_cast<float>(n.z()),
                      static_cast<float>(s),     static_cast<float>(t)};
  vertices.insert(vertices.end(), v, v + 8);
}

void MeshData::addQuadIndices(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
  const std::uint32_t idx[6] = {a, b, c, a, c, d};
  indices.insert(indices.end(), idx, idx + 6);
}

MeshData makeQuad(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                  const Eigen::Vector3d& p3, const Eigen::Vector3d& normal) {
  MeshData mesh;
  mesh.addVertex(p0, normal, 0.0, 0.0);
  mesh.addVertex(p1, normal, 1.0, 0.0);
  mesh.addVertex(p2, normal, 1.0, 1.0);
  mesh.addVertex(p3, normal, 0.0, 1.0);
  mesh.addQuadIndices(0, 1, 2, 3);
  return mesh;
}

namespace {
void appendMesh(MeshData& to, const MeshData& from) {
  const std::uint32_t base = to.vertexCount();
  to.vertices.insert(to.vertices.end(), from.vertices.begin(), from.vertices.end());
  for (std::uint32_t i : from.indices) to.indices.push_back(base + i);
}
Eigen::Vector3d onPlane(const Eigen::Vector2d& xy, double z) { return {xy.x(), xy.y(), z}; }
Eigen::Vector2d dir(double angle) { return {std::cos(angle), std::sin(angle)}; }
}  // namespace

MeshData makeBoxSides(const Eigen::Vector3d& size) {
  const double hx = 0.5 * size.x(), hy = 0.5 * size.y(), z0 = -size.z(), z1 = 0.0;
  MeshData box;
  using V = Eigen::Vector3d;
  appendMesh(box,
             makeQuad(V(hx, -hy, z0), V(hx, hy, z0), V(hx, hy, z1), V(hx, -hy, z1), V::UnitX()));
  appendMesh(
      box, makeQuad(V(-hx, hy, z0), V(-hx, -hy, z0), V(-hx, -hy, z1), V(-hx, hy, z1), -V::UnitX()));
  appendMesh(box,
             makeQuad(V(hx, hy, z0), V(-hx, hy, z0), V(-hx, hy, z1), V(hx, hy, z1), V::UnitY()));
  appendMesh(
      box, makeQuad(V(-hx, -hy, z0), V(hx, -hy, z0), V(hx, -hy, z1), V(-hx, -hy, z1), -V::UnitY()));
  appendMesh(box,
             makeQuad(V(-hx, -hy, z0), V(-hx, hy, z0), V(hx, hy, z0), V(hx, -hy, z0), -V::UnitZ()));
  return box;
}

std::vector<double> holeAngles(const Eigen::Vector2d& half_size, const Eigen::Vector2d& center,
                               int segments) {
  std::vector<double> angles;
  const double two_pi = 2.0 * M_PI;
  for (int i = 0; i < segments; ++i) angles.push_back(two_pi * i / segments);
  for (int sx = -1; sx <= 1; sx += 2) {
    for (int sy = -1; sy <= 1; sy += 2) {
      const Eigen::Vector2d corner(sx * half_size.x(), sy * half_size.y());
      double a = std::atan2(corner.y() - center.y(), corner.x() - center.x());
      if (a < 0.0) a += two_pi;
      angles.push_back(a);
    }
  }
  std::sort(angles.begin(), angles.end());
  angles.erase(std::unique(angles.begin(), angles.end(),
                           [](double a, double b) { return std::abs(a - b) < 1e-9; }),
               angles.end());
  return angles;
}

MeshData makeTopFaceWithHole(const Eigen::Vector2d& half_size, const Eigen::Vector2d& center,
                             double radius, const std::vector<double>& angles) {
  MeshData mesh;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  auto texcoord = [&](const Eigen::Vector2d& p, double* s, double* t) {
    *s = (p.x() + half_size.x()) / (2.0 * half_size.x());
    *t = (p.y() + half_size.y()) / (2.0 * half_size.y());
  };
  for (double a : angles) {
    const Eigen::Vector2d d = dir(a);
    // Ray from the centre to the rectangle boundary.
    double reach = 1e30;
    if (std::abs(d.x()) > 1e-12) {
      reach = std::min(reach, ((d.x() > 0 ? half_size.x() : -half_size.x()) - center.x()) / d.x());
    }
    if (std::abs(d.y()) > 1e-12) {
      reach = std::min(reach, ((d.y() > 0 ? half_size.y() : -half_size.y()) - center.y()) / d.y());
    }
    const Eigen::Vector2d inner = center + radius * d, outer = center + reach * d;
    double s, t;
    texcoord(inner, &s, &t);
    mesh.addVertex(onPlane(inner, 0.0), up, s, t);
    texcoord(outer, &s, &t);
    mesh.addVertex(onPlane(outer, 0.0), up, s, t);
  }
  const std::uint32_t n = static_cast<std::uint32_t>(angles.size());
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t j = (i + 1) % n;
    mesh.addQuadIndices(2 * i, 2 * i + 1, 2 * j + 1, 2 * j);
  }
  return mesh;
}

MeshData makeAnnulus(const Eigen::Vector2d& center, double r_in, double r_out,
                     const std::vector<double>& angles) {
  MeshData mesh;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  for (double a : angles) {
    mesh.addVertex(onPlane(center + r_in * dir(a), 0.0), up, 0.0, 0.0);
    mesh.addVertex(onPlane(center + r_out * dir(a), 0.0), up, 1.0, 0.0);
  }
  const std::uint32_t n = static_cast<std::uint32_t>(angles.size());
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t j = (i + 1) % n;
    mesh.addQuadIndices(2 * i, 2 * i + 1, 2 * j + 1, 2 * j);
  }
  return mesh;
}

MeshData makeHoleWall(const Eigen::Vector2d& center, double radius, double depth,
                      const std::vector<double>& angles) {
  MeshData mesh;
  for (double a : angles) {
    const Eigen::Vector2d d = dir(a);
    const Eigen::Vector3d inward(-d.x(), -d.y(), 0.0);
    mesh.addVertex(onPlane(center + radius * d, 0.0), inward, 0.0, 0.0);
    mesh.addVertex(onPlane(center + radius * d, -depth), inward, 0.0, 1.0);
  }
  const std::uint32_t n = static_cast<std::uint32_t>(angles.size());
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t j = (i + 1) % n;
    mesh.addQuadIndices(2 * i, 2 * i + 1, 2 * j + 1, 2 * j);
  }
  return mesh;
}

MeshData makeDisc(const Eigen::Vector2d& center, double radius, double z,
                  const std::vector<double>& angles) {
  MeshData mesh;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  mesh.addVertex(onPlane(center, z), up, 0.5, 0.5);
  for (double a : angles) mesh.addVertex(onPlane(center + radius * dir(a), z), up, 0.0, 0.0);
  const std::uint32_t n = static_cast<std::uint32_t>(angles.size());
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t idx[3] = {0, 1 + i, 1 + (i + 1) % n};
    mesh.indices.insert(mesh.indices.end(), idx, idx + 3);
  }
  return mesh;
}

MeshData makeCapsule(double radius, double length, int segments, int rings) {
  MeshData mesh;
  // Latitude rings from the bottom pole to the top pole; the two equators (at -length/2 and
  // +length/2) bound the cylinder.
  std::vector<std::pair<double, double>> latitudes;  // (phi, z offset)
  for (int j = 0; j <= rings; ++j)
    latitudes.emplace_back(-M_PI_2 + M_PI_2 * j / rings, -0.5 * length);
  for (int j = 0; j <= rings; ++j) latitudes.emplace_back(M_PI_2 * j / rings, 0.5 * length);
  for (const auto& [phi, z] : latitudes) {
    for (int i = 0; i <= segments; ++i) {
      const double theta = 2.0 * M_PI * i / segments;
      const Eigen::Vector3d n(std::cos(phi) * std::cos(theta), std::cos(phi) * std::sin(theta),
                              std::sin(phi));
      mesh.addVertex(radius * n + Eigen::Vector3d(0.0, 0.0, z), n,
                     static_cast<double>(i) / segments, 0.0);
    }
  }
  const std::uint32_t row = static_cast<std::uint32_t>(segments + 1);
  for (std::uint32_t r = 0; r + 1 < latitudes.size(); ++r) {
    for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(segments); ++i) {
      mesh.addQuadIndices(r * row + i, r * row + i + 1, (r + 1) * row + i + 1, (r + 1) * row + i);
    }
  }
  return mesh;
}

}  // namespace samfov::render_detail
