#pragma once
/// @file
/// Triangle meshes of the scene's primitives (private, no GL): interleaved vertices
/// x y z nx ny nz s t, in the primitive's own frame. Normals point out of the solid (into the
/// hole's recess for its wall and bottom).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace samfov::render_detail {

struct MeshData {
  std::vector<float> vertices;  // 8 floats per vertex
  std::vector<std::uint32_t> indices;

  void addVertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double s, double t);
  /// Two triangles a b c, a c d (a planar quad; vertices already added).
  void addQuadIndices(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d);
  std::uint32_t vertexCount() const { return static_cast<std::uint32_t>(vertices.size() / 8); }
};

/// A planar quad with corners p0..p3 (in order) and texture coordinates (0,0) (1,0) (1,1) (0,1).
MeshData makeQuad(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                  const Eigen::Vector3d& p3, const Eigen::Vector3d& normal);

/// The box below its top face: x in [-sx/2, sx/2], y in [-sy/2, sy/2], z in [-sz, 0]; the four
/// sides and the bottom (the top face is makeTopFaceWithHole).
MeshData makeBoxSides(const Eigen::Vector3d& size);

/// Angles (rad, ascending in [0, 2 pi)) of the hole's polygon: `segments` uniform angles plus the
/// directions of the top face's corners seen from the hole centre, so that the rim, the face
/// and the wall share their vertices without T-junctions.
std::vector<double> holeAngles(const Eigen::Vector2d& half_size, const Eigen::Vector2d& center,
                               int segments);

/// The top face z = 0 of the rectangle [-hx, hx] x [-hy, hy] minus the disc of `radius` at
/// `center` (radial strips between the circle and the rectangle's boundary); normal +z.
MeshData makeTopFaceWithHole(const Eigen::Vector2d& half_size, const Eigen::Vector2d& center,
                             double radius, const std::vector<double>& angles);
/// The ring r_in <= r <= r_out at `center`, z = 0, normal +z.
MeshData makeAnnulus(const Eigen::Vector2d& center, double r_in, double r_out,
                     const std::vector<double>& angles);
/// The hole's wall: a cylinder of `radius` from z = 0 down to z = -depth, normals toward the axis.
MeshData makeHoleWall(const Eigen::Vector2d& center, double radius, double depth,
                      const std::vector<double>& angles);
/// A disc at height z, normal +z.
MeshData makeDisc(const Eigen::Vector2d& center, double radius, double z,
                  const std::vector<double>& angles);

/// A capsule: the segment z in [-length/2, length/2] swept by a sphere of `radius`.
MeshData makeCapsule(double radius, double length, int segments = 32, int rings = 8);

}  // namespace samfov::render_detail
