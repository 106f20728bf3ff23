#pragma once
// ScanSession: the one way a host drives the engine for B-mode frames of a body — posed and breathing or
// at rest. It owns the Scanner and, with a rig, the posed body's mapper and GPU mapping, and keeps them in
// step with the pose:
//
//   auto session = ScanSession::create(ctx, body, std::move(posed_body), MappingMode::Inverse);
//   session->set_pose(pose, {.phase = 0.3});              // re-poses, rebuilds the mapper, GPU mapping
//   auto at = session->snap_to_skin(placement);           // onto the skin of the body as posed now
//   auto frame = session->scan(probe, *at);
//
// The identity at rest: in the rest pose without breath (every skinning matrix the identity, no breath
// offset) posed space is rest space; the scanner then gets the identity mapping and runs no mapping pass.
// Without a rig only the rest pose scans. Hosts (CLI commands, simulator, C ABI, Python through it) use
// this instead of assembling posed body -> mapper -> RigPointMapping -> Scanner::set_mapping themselves.
#include <memory>
#include <optional>

#include <glm/vec3.hpp>

#include "sonovox/gpu/context.h"
#include "sonovox/result.h"
#include "sonovox/rig/mapping.h"
#include "sonovox/rig/posed_body.h"
#include "sonovox/ultrasound/probe.h"
#include "sonovox/ultrasound/scanner.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

// Host milliseconds of the session's last calls (GPU stage times are in each UltrasoundFrame).
struct SessionTimings {
  double pose_ms = 0.0;  // set_pose / set_mapping_mode / attach_rig: pose, mapper, GPU mapping upload
  double snap_ms = 0.0;  // snap_to_skin
  double scan_ms = 0.0;  // scan (submission to image read back)
};

class ScanSession {
 public:
  // A body at rest, no rig: the identity mapping; any other pose or breath is refused.
  static Result<ScanSession> create(gpu::Context& ctx, const LabelVolume& body);
  // A body with a rig (PosedBody: rig loaded, ownership field built), in the posed body's current pose.
  // `body` is the rest-pose volume the posed body was made from; both must outlive the session.
  static Result<ScanSession> create(gpu::Context& ctx, const LabelVolume& body, PosedBody posed,
                                    MappingMode mode = MappingMode::Inverse);
  ScanSession(ScanSession&&) noexcept;
  ScanSession& operator=(ScanSession&&) noexcept;
  ~ScanSession();

  // Gives a session made without a rig one (the C ABI attaches it when a body is first posed).
  Status attach_rig(PosedBody posed);
  bool has_rig() const;

  // Poses and breathes the body and brings the mapper and the scanner's mapping up to date. Without a
  // rig, anything but the rest pose at breath phase 0 is InvalidArgument. A failing call leaves the
  // scanner's mapping as it was.
  Status set_pose(const Pose& pose, const BreathState& breath = {});
  Status set_mapping_mode(MappingMode mode);
  MappingMode mapping_mode() const;
  // True when the scanner maps posed = rest (no rig, or the rest pose without breath).
  bool mapping_is_identity() const;

  // The probe moved along its beam onto the skin of the body as posed now: the first posed point whose
  // rest point is body tissue (into the body from air, back out from inside). NotFound beyond search_mm.
  Result<ProbePlacement> snap_to_skin(const ProbePlacement& at, double search_mm = 1000.0);
  // The rest point of a posed point: the point itself at identity (read its label for air or tissue);
  // when posed, the mapper's rest point, nullopt when it maps outside the body (air).
  std::optional<glm::dvec3> to_rest(const glm::dvec3& posed_mm) const;
  Result<UltrasoundFrame> scan(const ProbeDesc& probe, const ProbePlacement& at, const ScanOptions& options = {});

  Scanner& scanner();
  const Scanner& scanner() const;
  const LabelVolume& body() const;
  PosedBody* posed();                 // null without a rig
  const PosedBody* posed() const;
  const RestMapper* mapper() const;   // the posed body's mapper; null at identity or without a rig
  const SessionTimings& timings() const;

 private:
  struct Impl;
  explicit ScanSession(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// snap_to_skin in posed space through a mapper (what ScanSession::snap_to_skin does when posed).
Result<ProbePlacement> snap_to_posed_skin(const RestMapper& mapper, const LabelVolume& body,
                                          const ProbePlacement& placement, double search_mm = 1000.0);

// True when the deformation maps every point onto itself (every skinning matrix the identity, no breath).
bool is_identity_deformation(const Deformation& deformation);

}  // namespace sonovox
