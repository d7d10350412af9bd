#include "seams/visibility/visibility.h"

#include <embree3/rtcore.h>
#include <Eigen/Geometry>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "seams/mesh/errors.h"
#include "seams/mesh/geometry.h"
#include "seams/mesh/stopwatch.h"

namespace visibility {
namespace {

constexpr int kPacket = 16;
constexpr int kLatitudes = 4;  // strata in height over the cap; even, so `all` has half in front

// The occluders as one Embree scene (device and scene released with it).
class Scene {
 public:
  explicit Scene(const mesh::TriMesh& mesh) : device_(rtcNewDevice(nullptr)) {
    if (!device_) throw std::runtime_error("visibility: Embree device: " + std::to_string(rtcGetDeviceError(nullptr)));
    scene_ = rtcNewScene(device_);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_LOW);
    RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), mesh.num_vertices()));
    auto* f = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), mesh.num_faces()));
    for (int i = 0; i < mesh.num_vertices(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(mesh.V(i, k));
    for (int i = 0; i < mesh.num_faces(); ++i)
      for (int k = 0; k < 3; ++k) f[3 * i + k] = static_cast<unsigned>(mesh.F(i, k));
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene_, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene_);
  }
  ~Scene() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;
  RTCScene get() const { return scene_; }

 private:
  RTCDevice device_;
  RTCScene scene_ = nullptr;
};

// The view set as a cap of directions around an axis: cos_alpha = -1 is the whole sphere,
// whose axis is then each point's normal (so that half the strata lie in front).
struct Cap {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double cos_alpha = -1.0;
  bool around_normal = true;
};

Eigen::Vector3d unit_axis(Axis a) {
  return a == Axis::x ? Eigen::Vector3d::UnitX() : a == Axis::y ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
}

Eigen::Vector3d front_axis(Axis up) {
  return up == Axis::y ? Eigen::Vector3d::UnitZ() : up == Axis::z ? Eigen::Vector3d(0, -1, 0) : Eigen::Vector3d::UnitY();
}

Cap view_cap(const VisibilityOptions& options) {
  switch (options.views) {
    case ViewSet::all: return {};
    case ViewSet::upright: return {unit_axis(options.up), 0.0, false};
    case ViewSet::front: return {front_axis(options.up), 0.5, false};
  }
  return {};
}

std::uint64_t mix(std::uint64_t x) {  // splitmix64's finalizer
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double unit_random(std::uint64_t key) { return static_cast<double>(mix(key) >> 11) * 0x1.0p-53; }

// Direction k of `count` for point `index`: stratum (latitude k / columns, column k % columns),
// jittered inside it, uniform in solid angle over the cap.
Eigen::Vector3d direction(const Cap& cap, const Eigen::Vector3d& axis, int count, long long index, int k) {
  const int columns = count / kLatitudes;
  const std::uint64_t key = static_cast<std::uint64_t>(index) * static_cast<std::uint64_t>(count) + k;
  const double z = 1.0 - (1.0 - cap.cos_alpha) * ((k / columns) + unit_random(2 * key)) / kLatitudes;
  const double phi = 2.0 * mesh::kPi * ((k % columns) + unit_random(2 * key + 1)) / columns;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  // Orthonormal frame around axis (Duff et al. 2017).
  const double sign = std::copysign(1.0, axis.z()), a = -1.0 / (sign + axis.z()), b = axis.x() * axis.y() * a;
  const Eigen::Vector3d t(1.0 + sign * axis.x() * axis.x() * a, sign * b, -sign * axis.x());
  const Eigen::Vector3d s(b, sign + axis.y() * axis.y() * a, -axis.y());
  return r * std::cos(phi) * t + r * std::sin(phi) * s + z * axis;
}

struct Ray {
  Eigen::Vector3d point, normal;
  bool back_closed = false;
};

// The escaping share of one point's `count` directions, one packet of 16 at a time.
double visibility_at(RTCScene scene, const Cap& cap, const Ray& p, double offset, int count, long long index,
                     long long& rays) {
  const bool around_normal = cap.around_normal && p.normal.squaredNorm() > 0;
  const Eigen::Vector3d axis = around_normal ? p.normal : cap.axis;
  // Around the normal the back half is the second half of the strata.
  const int cast_at_most = around_normal && p.back_closed ? count / 2 : count;
  int escaped = 0;
  for (int first = 0; first < cast_at_most; first += kPacket) {
    alignas(64) RTCRay16 packet;
    alignas(64) int valid[kPacket];
    int cast = 0;
    for (int i = 0; i < kPacket; ++i) {
      const Eigen::Vector3d d = direction(cap, axis, count, index, first + i);
      const double side = d.dot(p.normal) < 0 ? -1.0 : 1.0;
      valid[i] = side < 0 && p.back_closed ? 0 : -1;
      cast += valid[i] != 0;
      const Eigen::Vector3d o = p.point + side * offset * p.normal;
      packet.org_x[i] = static_cast<float>(o.x()), packet.org_y[i] = static_cast<float>(o.y());
      packet.org_z[i] = static_cast<float>(o.z());
      packet.dir_x[i] = static_cast<float>(d.x()), packet.dir_y[i] = static_cast<float>(d.y());
      packet.dir_z[i] = static_cast<float>(d.z());
      packet.tnear[i] = 0.0f, packet.tfar[i] = std::numeric_limits<float>::infinity();
      packet.time[i] = 0.0f, packet.mask[i] = 0xFFFFFFFFu, packet.id[i] = i, packet.flags[i] = 0;
    }
    if (cast == 0) continue;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcOccluded16(valid, scene, &context, &packet);
    rays += cast;
    for (int i = 0; i < kPacket; ++i)
      if (valid[i] && packet.tfar[i] >= 0.0f) ++escaped;  // an occluded ray's tfar is -inf
  }
  return static_cast<double>(escaped) / count;
}

void check_options(const VisibilityOptions& options) {
  if (options.rays < kPacket || options.rays % kPacket != 0 || options.rays > 4096)
    throw mesh::InvalidInput("visibility: rays = " + std::to_string(options.rays) +
                             ", expected a multiple of 16 in 16..4096");
  if (!(options.offset > 0.0 && options.offset <= 0.1))
    throw mesh::InvalidInput("visibility: offset = " + std::to_string(options.offset) + ", expected in (0, 0.1]");
}

// Visibility of every ray origin, in parallel (each point's result depends on it alone).
Eigen::VectorXd visibility_of(const mesh::TriMesh& mesh, const std::vector<Ray>& points,
                              const VisibilityOptions& options, long long& rays) {
  check_options(options);
  const long long n = static_cast<long long>(points.size());
  Eigen::VectorXd V = Eigen::VectorXd::Ones(n);
  if (mesh.num_faces() == 0 || n == 0) return V;
  const Scene scene(mesh);
  const Cap cap = view_cap(options);
  const double offset = options.offset * std::max(mesh::bounding_box_diagonal(mesh), 1e-300);
  std::atomic<long long> total{0};
  tbb::parallel_for(tbb::blocked_range<long long>(0, n, 512), [&](const tbb::blocked_range<long long>& range) {
    long long cast = 0;
    for (long long i = range.begin(); i < range.end(); ++i)
      V(i) = visibility_at(scene.get(), cap, points[i], offset, options.rays, i, cast);
    total += cast;
  });
  rays = total;
  return V;
}

// Per face: true when its component has no boundary edge.
std::vector<bool> closed_faces(const mesh::EdgeTopology& topo) {
  int count = 0;
  const Eigen::VectorXi comp = mesh::face_components(topo, &count);
  std::vector<bool> closed(count, true);
  for (int e = 0; e < topo.num_edges(); ++e)
    if (topo.is_boundary_edge(e)) closed[comp(topo.EF(e, 0))] = false;
  std::vector<bool> out(topo.num_faces());
  for (int f = 0; f < topo.num_faces(); ++f) out[f] = closed[comp(f)];
  return out;
}

}  // namespace

std::string to_string(ViewSet views) {
  switch (views) {
    case ViewSet::all: return "all";
    case ViewSet::upright: return "upright";
    case ViewSet::front: return "front";
  }
  return "unknown";
}

std::string to_string(Axis axis) { return axis == Axis::x ? "x" : axis == Axis::y ? "y" : "z"; }

Eigen::VectorXd point_visibility(const mesh::TriMesh& mesh, const Eigen::MatrixXd& points,
                                 const Eigen::MatrixXd& normals, const std::vector<bool>& back_closed,
                                 const VisibilityOptions& options) {
  const long long n = points.rows();
  if (points.cols() != 3 || normals.rows() != n || normals.cols() != 3 ||
      (!back_closed.empty() && static_cast<long long>(back_closed.size()) != n))
    throw mesh::InvalidInput("point_visibility: points, normals and back_closed must be #P x 3, #P x 3 and #P");
  std::vector<Ray> rays(n);
  for (long long i = 0; i < n; ++i) {
    if (!points.row(i).allFinite() || !normals.row(i).allFinite())
      throw mesh::InvalidInput("point_visibility: point " + std::to_string(i) + " is not finite");
    const Eigen::Vector3d normal = normals.row(i).transpose();
    rays[i] = {points.row(i).transpose(), normal.norm() > 0 ? normal.normalized() : normal,
               !back_closed.empty() && back_closed[i]};
  }
  long long cast = 0;
  return visibility_of(mesh, rays, options, cast);
}

EdgeVisibility edge_visibility(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo,
                               const VisibilityOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<bool> closed = closed_faces(topo);
  std::vector<Eigen::Vector3d> normal(mesh.num_vertices(), Eigen::Vector3d::Zero());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);  // area-weighted
    for (int k = 0; k < 3; ++k) normal[mesh.F(f, k)] += n;
  }
  std::vector<Ray> rays;
  std::vector<int> used;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (topo.vertex_corner(v) < 0) continue;
    used.push_back(v);
    const double length = normal[v].norm();
    rays.push_back({mesh.V.row(v).transpose(), length > 0 ? Eigen::Vector3d(normal[v] / length) : Eigen::Vector3d::Zero(),
                    closed[topo.vertex_corner(v) / 3]});
  }
  EdgeVisibility out;
  const Eigen::VectorXd at_used = visibility_of(mesh, rays, options, out.rays);
  out.vertex = Eigen::VectorXd::Ones(mesh.num_vertices());
  for (size_t i = 0; i < used.size(); ++i) out.vertex(used[i]) = at_used(i);
  out.V.resize(topo.num_edges());
  for (int e = 0; e < topo.num_edges(); ++e) out.V(e) = 0.5 * (out.vertex(topo.EV(e, 0)) + out.vertex(topo.EV(e, 1)));
  out.seconds = mesh::seconds_since(start);
  return out;
}

std::vector<double> seam_weight_factors(const Eigen::VectorXd& V, const HideOptions& options) {
  if (!(std::isfinite(options.gamma) && options.gamma >= 0.0))
    throw mesh::InvalidInput("hide seams: gamma = " + std::to_string(options.gamma) + ", expected >= 0");
  if (!(std::isfinite(options.epsilon) && options.epsilon > 0.0))
    throw mesh::InvalidInput("hide seams: epsilon = " + std::to_string(options.epsilon) + ", expected > 0");
  if (options.gamma == 0.0) return {};
  std::vector<double> factor(V.size());
  for (int e = 0; e < V.size(); ++e) factor[e] = std::pow(options.epsilon + V(e), options.gamma);
  return factor;
}

double visible_length(const mesh::TriMesh& mesh, const mesh::EdgeTopology& topo, const Eigen::VectorXd& V,
                      const std::vector<bool>& edges) {
  double length = 0.0;
  for (int e = 0; e < topo.num_edges(); ++e)
    if (edges[e]) length += V(e) * (mesh.V.row(topo.EV(e, 0)) - mesh.V.row(topo.EV(e, 1))).norm();
  return length;
}

}  // namespace visibility
