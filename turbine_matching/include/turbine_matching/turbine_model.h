// The turbine model: tower + thin disc standing for the swept rotor (+ optional nacelle), in the
// turbine frame of docs/CONTRACTS.md (origin on the tower axis at the foot, z up, +x along the
// rotor axis out of the front face, disc centred at (+rotor_overhang, 0, hub_height)). ROS-free:
// Eigen + PCL only. The same geometry is produced by models/generate_turbine_model.py (Blender);
// test_turbine_model checks both agree (Chamfer distance).
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <turbine_description/dimensions.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace turbine_matching {

/// The turbine's dimensions (the stack's one definition, turbine_description/dimensions.h: names,
/// units, defaults, ranges as docs/CONTRACTS.md section 2) plus this package's model option.
struct TurbineDimensions : turbine_description::TurbineDimensions {
  bool with_nacelle = true;  ///< include the nacelle box in the model
};

/// Empty string if the dimensions are physically consistent, otherwise every problem, naming the
/// offending values (turbine_description::validate(), e.g. "rotor_radius (50 m) + 2 m must be
/// below hub_height (45 m): the blade tips would hit the ground").
inline std::string validateDimensions(const TurbineDimensions& dims) {
  return turbine_description::validate(dims);
}

/// Which part of the turbine a triangle / point belongs to (stored in pcl::PointXYZL::label).
enum class ModelPart : std::uint32_t { kTower = 0, kDisc = 1, kNacelle = 2 };

/// A triangle mesh with a part id per triangle.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;  ///< indices into vertices
  std::vector<ModelPart> triangle_parts;   ///< one per triangle
};

/// Builds the model mesh directly from the dimensions (same geometry as the Blender script).
/// `segments`: number of facets around the tower and the disc.
/// Tower: open tapered tube (no caps: the foot stands on the ground, the top is under the nacelle)
/// from z = 0 to z = hub_height - nacelle_height/2. Disc: closed cylinder (two triangle-fan caps +
/// side). Nacelle: closed box (if with_nacelle). Vertex k of a ring is at angle 2*pi*k/segments.
/// Throws std::invalid_argument if validateDimensions() fails or segments is outside [8, 4096].
TriangleMesh buildTurbineMesh(const TurbineDimensions& dims, int segments = 64);

/// Loads a Wavefront OBJ (as exported by Blender with forward_axis='Y', up_axis='Z'). Object or
/// group names containing "tower", "disc"/"rotor", "nacelle" set the part (default kTower).
/// Returns false and sets *error on failure (missing file, no faces, bad index).
/// Supports `v`, `f` (n-gons are fan-triangulated; `v/vt/vn` and negative indices accepted), `o`,
/// `g`; other statements (vn, vt, s, usemtl, mtllib, l) are ignored.
bool loadObj(const std::string& path, TriangleMesh* mesh, std::string* error);

/// Area-weighted uniform sampling of the mesh surface: `points_per_m2` points per square metre in
/// expectation, deterministic for a given seed. label = ModelPart of the source triangle.
/// round(meshArea * points_per_m2) points: each picks a triangle with probability proportional to
/// its area, then a uniform barycentric point. The random stream (std::mt19937 raw output) is the
/// same with every standard library. Throws std::invalid_argument if points_per_m2 is not finite
/// and > 0, the result would exceed kMaxModelPoints, a triangle indexes a missing vertex, or
/// triangle_parts does not have one entry per triangle. A mesh without area gives an empty cloud.
pcl::PointCloud<pcl::PointXYZL>::Ptr sampleMesh(const TriangleMesh& mesh, double points_per_m2,
                                                std::uint32_t seed);

/// Total surface area of the mesh [m^2] (indices must be valid, as loadObj() guarantees).
double meshArea(const TriangleMesh& mesh);

/// The cloud the matcher aligns to: tower and nacelle surfaces sampled at `spacing_m`, and the
/// disc sampled as a *volume* (layers across rotor_width, spacing_m apart), because the turning
/// blades leave returns throughout the swept slab, not only on its two faces. label = ModelPart.
/// Deterministic (no random numbers): tower rings along the slant and cell-centred grids on the
/// nacelle faces, disc layers from the back face to the front face, each layer concentric rings
/// spacing_m apart (the centre point included). About 3 ms for the default turbine at 0.5 m
/// (60k points; measured with `sample_model --matching-model 0.5`).
/// Throws std::invalid_argument if validateDimensions() fails, spacing_m is not finite and > 0, or
/// the result would exceed kMaxModelPoints.
pcl::PointCloud<pcl::PointXYZL>::Ptr buildMatchingModel(const TurbineDimensions& dims,
                                                        double spacing_m);

/// Upper bound on the points sampleMesh() / buildMatchingModel() produce (guards against a typo
/// such as a density of 1e6 points/m^2 eating the drone's memory).
constexpr std::size_t kMaxModelPoints = 50000000;

/// Human-readable name of a part ("tower", "rotor_disc", "nacelle"): the Blender object names.
const char* partName(ModelPart part);

}  // namespace turbine_matching
