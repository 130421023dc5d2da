#include "physics/ground.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>

#include "kinefit/error.hpp"

namespace kinefit::internal {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Element (row, col) of a row-major 3x3 MuJoCo rotation; column j is the geom's axis j in world.
double matrixAt(const mjtNum* xmat, int row, int col) { return xmat[3 * row + col]; }

// The plane normal in the geom's own frame: R^T n.
Eigen::Vector3d normalInGeomFrame(const mjtNum* xmat, const Eigen::Vector3d& normal) {
  Eigen::Vector3d local;
  for (int j = 0; j < 3; ++j) {
    local[j] = matrixAt(xmat, 0, j) * normal[0] + matrixAt(xmat, 1, j) * normal[1] + matrixAt(xmat, 2, j) * normal[2];
  }
  return local;
}

// The mesh vertex lowest along the local normal, in the geom's frame [m]. MuJoCo stores a mesh's
// vertices in the frame of the geom that uses it (the compiler re-centres the mesh).
Eigen::Vector3d meshSupportPoint(const mjModel* m, int mesh, const Eigen::Vector3d& local_normal) {
  const int first = m->mesh_vertadr[mesh];
  const int count = m->mesh_vertnum[mesh];
  double lowest = kInfinity;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  for (int v = first; v < first + count; ++v) {
    const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3f>(m->mesh_vert + 3 * v).cast<double>();
    const double height = local_normal.dot(p);
    if (height < lowest) {
      lowest = height;
      point = p;
    }
  }
  return point;
}

// The lowest and highest geom points [m, world z] at d's kinematics, over geoms of moving
// bodies; false when there is no such geom.
bool verticalExtent(const mjModel* m, const mjData* d, double* lowest, double* highest) {
  FloorPlane up, down;
  down.normal = -Eigen::Vector3d::UnitZ();
  *lowest = kInfinity;
  *highest = -kInfinity;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == 0) continue;
    const double below = geomPlaneDistance(m, d, g, up);
    if (!std::isfinite(below)) continue;
    *lowest = std::min(*lowest, below);
    *highest = std::max(*highest, -geomPlaneDistance(m, d, g, down));
  }
  return std::isfinite(*lowest);
}

// Value at fraction p (0..1) of the sorted values (nearest rank from below); values non-empty.
double percentileOf(std::vector<double> values, double p) {
  const size_t index = static_cast<size_t>(std::clamp(p, 0.0, 1.0) * (values.size() - 1));
  std::nth_element(values.begin(), values.begin() + index, values.end());
  return values[index];
}

// Median of the values in the window [s, s + width] holding the most values, over the window
// starts s (themselves values) in [from, to]; ties go to the lowest start. values non-empty.
double densestWindowMedian(std::vector<double> values, double from, double to, double width) {
  std::sort(values.begin(), values.end());
  size_t best_begin = 0, best_end = 0;
  size_t end = 0;
  for (size_t begin = 0; begin < values.size(); ++begin) {
    if (values[begin] < from) continue;
    if (values[begin] > to) break;
    end = std::max(end, begin);
    while (end < values.size() && values[end] <= values[begin] + width) ++end;
    if (end - begin > best_end - best_begin) {
      best_begin = begin;
      best_end = end;
    }
  }
  if (best_end == best_begin) return from;
  return values[best_begin + (best_end - best_begin - 1) / 2];
}

std::string formatMetres(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f m", value);
  return text;
}

}  // namespace

bool findFloorPlane(const mjModel* m, FloorPlane* plane) {
  int chosen = -1;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_type[g] != mjGEOM_PLANE || m->geom_bodyid[g] != 0) continue;
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    if (name && std::string(name) == "floor") {
      chosen = g;
      break;
    }
    if (chosen < 0) chosen = g;
  }
  if (chosen < 0) return false;
  // A plane's normal is its local z axis; world-body geoms carry their world pose in the model.
  mjtNum xmat[9];
  mju_quat2Mat(xmat, m->geom_quat + 4 * chosen);
  plane->normal = Eigen::Vector3d(xmat[2], xmat[5], xmat[8]).normalized();
  plane->offset = plane->normal.dot(Eigen::Vector3d(m->geom_pos[3 * chosen], m->geom_pos[3 * chosen + 1],
                                                    m->geom_pos[3 * chosen + 2]));
  plane->geom = chosen;
  return true;
}

bool geomLowestPoint(const mjModel* m, const mjData* d, int geom, const FloorPlane& plane, Eigen::Vector3d* point) {
  const mjtNum* xmat = d->geom_xmat + 9 * geom;
  const mjtNum* size = m->geom_size + 3 * geom;
  const Eigen::Vector3d n = normalInGeomFrame(xmat, plane.normal);
  const auto signOf = [](double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); };
  // The support point in the geom's frame: the surface point furthest against the normal.
  Eigen::Vector3d local;
  switch (m->geom_type[geom]) {
    case mjGEOM_SPHERE:
      local = -size[0] * n;
      break;
    case mjGEOM_CAPSULE:  // radius size[0], half-length size[1] along local z
      local = Eigen::Vector3d(0, 0, -size[1] * signOf(n[2])) - size[0] * n;
      break;
    case mjGEOM_CYLINDER: {
      const double radial = std::hypot(n[0], n[1]);
      local = Eigen::Vector3d(0, 0, -size[1] * signOf(n[2]));
      if (radial > 0) local += Eigen::Vector3d(-size[0] * n[0] / radial, -size[0] * n[1] / radial, 0);
      break;
    }
    case mjGEOM_ELLIPSOID: {
      const Eigen::Vector3d scaled(size[0] * size[0] * n[0], size[1] * size[1] * n[1], size[2] * size[2] * n[2]);
      local = -scaled / std::sqrt(std::max(1e-300, scaled.dot(n)));
      break;
    }
    case mjGEOM_BOX:
      local = Eigen::Vector3d(-size[0] * signOf(n[0]), -size[1] * signOf(n[1]), -size[2] * signOf(n[2]));
      break;
    case mjGEOM_MESH:
      local = meshSupportPoint(m, m->geom_dataid[geom], n);
      break;
    default:  // planes and height fields have no lowest point
      return false;
  }
  const mjtNum* centre = d->geom_xpos + 3 * geom;
  for (int i = 0; i < 3; ++i) {
    (*point)[i] = centre[i] + matrixAt(xmat, i, 0) * local[0] + matrixAt(xmat, i, 1) * local[1] +
                  matrixAt(xmat, i, 2) * local[2];
  }
  return true;
}

double geomPlaneDistance(const mjModel* m, const mjData* d, int geom, const FloorPlane& plane) {
  Eigen::Vector3d lowest;
  if (!geomLowestPoint(m, d, geom, plane, &lowest)) return kInfinity;
  return plane.normal.dot(lowest) - plane.offset;
}

std::vector<FootKeypoint> footKeypoints(const Model& model, double max_share) {
  const mjModel* m = model.mj.get();
  std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m), mj_deleteData);
  mju_copy(d->qpos, m->qpos0, m->nq);
  mj_kinematics(m, d.get());
  double lowest = 0, highest = 0;
  std::vector<FootKeypoint> feet;
  if (!verticalExtent(m, d.get(), &lowest, &highest)) return feet;
  const double stature = highest - lowest;
  for (size_t k = 0; k < model.keypoint_site.size(); ++k) {
    const int site = model.keypoint_site[k];
    if (site < 0) continue;
    const double above_sole = d->site_xpos[3 * site + 2] - lowest;
    if (above_sole <= max_share * stature) feet.push_back({static_cast<int>(k), site, above_sole});
  }
  return feet;
}

std::vector<double> keypointSoles(const Model& model, const KeypointSequence& keypoints, double scale) {
  if (!(scale > 0)) throw Error("ground estimate: the root scale must be positive, got " + std::to_string(scale));
  const std::vector<FootKeypoint> feet = footKeypoints(model);
  if (feet.empty()) {
    throw Error("--ground auto: layout '" + model.layout.name + "' maps no keypoint of " + model.mjcf_path +
                " near the soles at rest (ankle, heel or toe sites); give --ground HEIGHT or none");
  }
  // Per frame, where the sole under the lowest foot keypoint would be, in the model's frame.
  std::vector<double> soles(keypoints.frames, kInfinity);
  for (int f = 0; f < keypoints.frames; ++f) {
    for (const FootKeypoint& foot : feet) {
      if (foot.keypoint >= keypoints.keypoints || !keypoints.present(f, foot.keypoint)) continue;
      soles[f] = std::min(soles[f], scale * keypoints.point(f, foot.keypoint).z() - foot.sole_offset);
    }
  }
  return soles;
}

GroundEstimate groundFromSoles(const std::vector<double>& per_frame, const GroundOptions& options) {
  std::vector<double> soles;
  soles.reserve(per_frame.size());
  for (double s : per_frame) {
    if (std::isfinite(s)) soles.push_back(s);
  }
  GroundEstimate estimate;
  estimate.foot_frames = static_cast<int>(soles.size());
  if (soles.empty()) {
    estimate.reason = "no frame has a foot keypoint (ankle, heel or toe); the floor is unknown";
    return estimate;
  }
  // A low percentile ignores the few frames where noise puts a foot below the floor, but on noisy
  // data it sits about 1.6 noise deviations low. The frames of a planted foot cluster just above
  // it, so the height is the median of the densest window (2 x mode_window wide) that starts
  // within the contact band above the percentile: the mode of the stance frames.
  const double low = percentileOf(soles, options.percentile);
  estimate.height = densestWindowMedian(soles, low, low + options.contact_tolerance, 2 * options.mode_window);
  for (double s : soles) {
    if (std::abs(s - estimate.height) <= options.contact_tolerance) ++estimate.contact_frames;
  }
  estimate.confidence = static_cast<double>(estimate.contact_frames) / soles.size();
  estimate.spread = std::max(0.0, percentileOf(soles, 0.5) - estimate.height);
  estimate.reliable = estimate.confidence >= options.min_confidence && estimate.spread <= options.max_spread;
  char text[256];
  std::snprintf(text, sizeof text, "%d of %d frames have a foot within %.3f m of the floor at %s (%.0f%%, need %.0f%%); "
                "median lowest foot %s above it (limit %s)",
                estimate.contact_frames, estimate.foot_frames, options.contact_tolerance,
                formatMetres(estimate.height).c_str(), 100 * estimate.confidence, 100 * options.min_confidence,
                formatMetres(estimate.spread).c_str(), formatMetres(options.max_spread).c_str());
  estimate.reason = std::string(estimate.reliable ? "reliable: " : "not reliable: ") + text;
  return estimate;
}

GroundEstimate estimateGround(const Model& model, const KeypointSequence& keypoints, double scale,
                              const GroundOptions& options) {
  return groundFromSoles(keypointSoles(model, keypoints, scale), options);
}

}  // namespace kinefit::internal
