// ScanSession (see sonovox/session/scan_session.h).
#include "sonovox/session/scan_session.h"

#include <chrono>
#include <cmath>

namespace sonovox {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

bool is_rest_pose(const Pose& pose) {
  if (pose.root != glm::dmat4(1.0)) return false;
  for (const auto& [joint, q] : pose.rotations) {
    if (std::abs(std::abs(q.w) - 1.0) > 1e-12) return false;
  }
  return true;
}

}  // namespace

bool is_identity_deformation(const Deformation& d) {
  if (d.breath.amount != 0.0) return false;
  for (const glm::dmat4& m : d.skinning) {
    for (int c = 0; c < 4; ++c) {
      for (int k = 0; k < 4; ++k) {
        if (std::abs(m[c][k] - (c == k ? 1.0 : 0.0)) >= 1e-9) return false;
      }
    }
  }
  return true;
}

Result<ProbePlacement> snap_to_posed_skin(const RestMapper& mapper, const LabelVolume& body,
                                          const ProbePlacement& placement, double search_mm) {
  SVX_TRY(validate(placement));
  const ProbeFrame f = make_probe_frame(placement);
  auto is_body = [&](const glm::dvec3& p) {
    const auto q = mapper.map(p);
    return q && body.label_at_world(*q) != 0;
  };
  const double step = 0.5 * body.voxel_mm();
  const bool inside = is_body(f.position_mm);
  // In air: walk into the body to the first body point. Inside: walk back out to the first air point.
  const double dir = inside ? -1.0 : 1.0;
  for (double t = step; t <= search_mm; t += step) {
    const glm::dvec3 p = f.position_mm + dir * t * f.beam;
    if (is_body(p) == inside) continue;
    const glm::dvec3 p_in = inside ? p - dir * step * f.beam : p;
    const glm::dvec3 p_out = inside ? p : p - dir * step * f.beam;
    ProbePlacement out = placement;
    // The skin there is the smooth surface body_occupancy = 1/2 carried by the owner of the body point
    // found: map() stops at the body's voxels, the surface lies up to half a voxel beyond them at the
    // staircase's inner corners. Searched a voxel either side of the step, then bisected.
    const glm::dvec3 q_in = *mapper.map(p_in);
    const int owner = mapper.field().owner_at_world(q_in);
    auto smooth_body = [&](const glm::dvec3& x) {
      return body_occupancy(body, mapper.map_as_owner(x, owner, q_in)) >= 0.5;
    };
    const double sub = 0.125 * body.voxel_mm();
    glm::dvec3 prev = p_in - body.voxel_mm() * f.beam;
    if (!smooth_body(prev)) {
      for (int k = 1; k <= 16; ++k) {
        const glm::dvec3 x = prev + sub * f.beam;
        if (smooth_body(x)) {
          out.position_mm = bisect_surface(smooth_body, x, prev);
          return out;
        }
        prev = x;
      }
    }
    // No smooth crossing near the step (a sliver thinner than a voxel): the voxels' own boundary, bisected.
    out.position_mm = bisect_surface(is_body, p_in, p_out);
    return out;
  }
  return fail(ErrorCode::NotFound, "snap to skin: no posed skin within ", search_mm, " mm along the beam from (",
              f.position_mm.x, ", ", f.position_mm.y, ", ", f.position_mm.z, ")");
}

struct ScanSession::Impl {
  gpu::Context* ctx = nullptr;
  const LabelVolume* body = nullptr;
  std::optional<Scanner> scanner;
  std::optional<PosedBody> posed;
  MappingMode mode = MappingMode::Inverse;
  std::optional<RestMapper> mapper;             // while the body is deformed
  std::shared_ptr<RigPointMapping> gpu_map;     // made at the first deformed pose, reused after
  std::shared_ptr<IdentityMapping> identity = std::make_shared<IdentityMapping>();
  bool identity_active = true;
  SessionTimings timings;

  // The mapper and the scanner's mapping for the posed body's current deformation.
  Status refresh() {
    if (!posed || is_identity_deformation(posed->deformation())) {
      mapper.reset();
      scanner->set_mapping(identity);
      identity_active = true;
      return ok_status();
    }
    auto m = posed->mapper(mode);  // reuses the field's rest-pose data
    if (!m) return m.error();
    if (!gpu_map) {
      auto g = RigPointMapping::create(*ctx, posed->field());
      if (!g) return g.error();
      gpu_map = std::shared_ptr<RigPointMapping>(std::move(*g));
    }
    if (Status st = gpu_map->set(*m); !st) return st;
    mapper.emplace(std::move(*m));
    scanner->set_mapping(gpu_map);
    identity_active = false;
    return ok_status();
  }
};

ScanSession::ScanSession(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ScanSession::ScanSession(ScanSession&&) noexcept = default;
ScanSession& ScanSession::operator=(ScanSession&&) noexcept = default;
ScanSession::~ScanSession() = default;

Result<ScanSession> ScanSession::create(gpu::Context& ctx, const LabelVolume& body) {
  auto scanner = Scanner::create(ctx, body);
  if (!scanner) return scanner.error();
  auto impl = std::make_unique<Impl>();
  impl->ctx = &ctx;
  impl->body = &body;
  impl->scanner.emplace(std::move(*scanner));
  impl->scanner->set_mapping(impl->identity);
  return ScanSession(std::move(impl));
}

Result<ScanSession> ScanSession::create(gpu::Context& ctx, const LabelVolume& body, PosedBody posed,
                                        MappingMode mode) {
  auto s = create(ctx, body);
  if (!s) return s.error();
  s->impl_->mode = mode;
  SVX_TRY(s->attach_rig(std::move(posed)));
  return s;
}

Status ScanSession::attach_rig(PosedBody posed) {
  const auto t0 = std::chrono::steady_clock::now();
  if (&posed.body() != impl_->body) {
    return fail(ErrorCode::InvalidArgument, "scan session: the posed body was made from another volume than the "
                                            "session's body");
  }
  impl_->posed.emplace(std::move(posed));
  impl_->gpu_map.reset();  // its field was the old rig's
  Status st = impl_->refresh();
  impl_->timings.pose_ms = ms_since(t0);
  return st;
}

bool ScanSession::has_rig() const { return impl_->posed.has_value(); }

Status ScanSession::set_pose(const Pose& pose, const BreathState& breath) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!impl_->posed) {
    const double phase = breath.phase - std::floor(breath.phase);
    if (!std::isfinite(breath.phase) || !is_rest_pose(pose) || (phase != 0.0 && breath.model != BreathModel::None)) {
      return fail(ErrorCode::InvalidArgument, "pose '", pose.name, "' / breath phase ", breath.phase,
                  " need a rig (--rig); this body has none, so it scans at rest only");
    }
    return ok_status();
  }
  if (Status st = impl_->posed->set_pose(pose, breath); !st) return st;
  Status st = impl_->refresh();
  impl_->timings.pose_ms = ms_since(t0);
  return st;
}

Status ScanSession::set_mapping_mode(MappingMode mode) {
  const auto t0 = std::chrono::steady_clock::now();
  impl_->mode = mode;
  Status st = impl_->refresh();
  impl_->timings.pose_ms = ms_since(t0);
  return st;
}

MappingMode ScanSession::mapping_mode() const { return impl_->mode; }
bool ScanSession::mapping_is_identity() const { return impl_->identity_active; }

Result<ProbePlacement> ScanSession::snap_to_skin(const ProbePlacement& at, double search_mm) {
  const auto t0 = std::chrono::steady_clock::now();
  Result<ProbePlacement> r = impl_->mapper ? snap_to_posed_skin(*impl_->mapper, *impl_->body, at, search_mm)
                                           : sonovox::snap_to_skin(*impl_->body, at, search_mm);
  impl_->timings.snap_ms = ms_since(t0);
  return r;
}

std::optional<glm::dvec3> ScanSession::to_rest(const glm::dvec3& posed_mm) const {
  if (!impl_->mapper) return posed_mm;
  return impl_->mapper->map(posed_mm);
}

Result<UltrasoundFrame> ScanSession::scan(const ProbeDesc& probe, const ProbePlacement& at,
                                          const ScanOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  auto frame = impl_->scanner->scan(probe, at, options);
  impl_->timings.scan_ms = ms_since(t0);
  return frame;
}

Scanner& ScanSession::scanner() { return *impl_->scanner; }
const Scanner& ScanSession::scanner() const { return *impl_->scanner; }
const LabelVolume& ScanSession::body() const { return *impl_->body; }
PosedBody* ScanSession::posed() { return impl_->posed ? &*impl_->posed : nullptr; }
const PosedBody* ScanSession::posed() const { return impl_->posed ? &*impl_->posed : nullptr; }
const RestMapper* ScanSession::mapper() const { return impl_->mapper ? &*impl_->mapper : nullptr; }
const SessionTimings& ScanSession::timings() const { return impl_->timings; }

}  // namespace sonovox
