// C ABI: rigs, poses, breathing and the posed -> rest mapping. The simulator's ScanSession (engine/session,
// the same object the CLI and the simulator window drive) poses the body, builds the mapper and hands the
// scanner the rig's mapping, or the identity at rest.
#include "capi_internal.h"

#include "sonovox/rig/mapping.h"
#include "sonovox/rig/posed_body.h"

namespace ci = sonovox::capi_internal;
using namespace sonovox;

svx_simulator::svx_simulator() = default;
svx_simulator::~svx_simulator() {
  if (copy_pending && copy_fence) (void)copy_fence.wait();
}

namespace sonovox::capi_internal {

bool at_rest(const svx_simulator& sim) {
  const bool rest_pose = sim.pose.rotations.empty() && sim.pose.root == glm::dmat4(1.0);
  const double phase = sim.breath_phase - std::floor(sim.breath_phase);
  const bool exhaled = sim.breath_model == SVX_BREATH_NONE || phase == 0.0;
  return sim.rig == nullptr || (rest_pose && exhaled);
}

namespace {

MappingMode engine_mode(svx_mapping_mode m) {
  return m == SVX_MAPPING_SPHERE ? MappingMode::Sphere : m == SVX_MAPPING_HULL ? MappingMode::Hull : MappingMode::Inverse;
}

// Brings the session's posed body, mapper and GPU mapping up to date with the simulator's state (the
// posed body is made at the first posed or breathing call: its ownership field takes seconds).
Status update_rig_state(svx_simulator& sim) {
  ScanSession& session = *sim.session;
  if (!session.has_rig()) {
    auto posed = PosedBody::create(sim.body->volume, sim.rig->rig);
    if (!posed) return posed.error();
    if (Status st = session.attach_rig(std::move(posed).value()); !st) return st;
    sim.rig_dirty = true;
  }
  if (!sim.rig_dirty) return ok_status();
  if (sim.mapping == SVX_MAPPING_IDENTITY) {
    return fail(ErrorCode::InvalidArgument, "the body is posed or breathing but the mapping is IDENTITY: choose "
                                            "SVX_MAPPING_SPHERE, HULL or INVERSE (svx_simulator_set_mapping)");
  }
  BreathState breath;
  breath.phase = sim.breath_phase;
  breath.model = sim.breath_model == SVX_BREATH_BONE_SCALE ? BreathModel::BoneScale
                 : sim.breath_model == SVX_BREATH_NONE     ? BreathModel::None
                                                           : BreathModel::OrganMotion;
  if (session.mapping_mode() != engine_mode(sim.mapping)) {
    if (Status st = session.set_mapping_mode(engine_mode(sim.mapping)); !st) return st;
  }
  if (Status st = session.set_pose(sim.pose, breath); !st) return st;
  sim.rig_dirty = false;
  return ok_status();
}

}  // namespace

Status apply_body_state(svx_simulator& sim) {
  if (at_rest(sim)) {
    // rest == posed: the identity (a session that was posed goes back to the rest pose)
    if (sim.session->has_rig() && !sim.session->mapping_is_identity()) {
      if (Status st = sim.session->set_pose(Pose{}, {}); !st) return st;
      sim.rig_dirty = true;
    }
    return ok_status();
  }
  return update_rig_state(sim);
}

Status slice_point_map(svx_simulator& sim, PointMapFn& map) {
  map = {};
  if (at_rest(sim)) return ok_status();
  if (Status st = update_rig_state(sim); !st) return st;
  const ScanSession* session = &*sim.session;
  if (session->mapping_is_identity()) return ok_status();
  map = [session](const glm::dvec3& p) {  // outside the body: far outside the grid (air)
    const std::optional<glm::dvec3> q = session->to_rest(p);
    return q ? *q : glm::dvec3(1e9);
  };
  return ok_status();
}

Result<ProbePlacement> snap_posed(svx_simulator& sim, const ProbePlacement& at, double search_mm) {
  if (at_rest(sim)) return snap_to_skin(sim.body->volume, at, search_mm);
  SVX_TRY(update_rig_state(sim));
  return sim.session->snap_to_skin(at, search_mm);
}

}  // namespace sonovox::capi_internal

namespace {

svx_status set_pose(svx_simulator* sim, const char* fn, Result<Pose> pose) {
  if (!pose) return ci::set_error(sim->ctx, ci::to_status(pose.error().code), std::string(fn) + ": " + pose.error().message);
  if (Status st = check_pose(sim->rig->rig.skeleton, *pose); !st) {
    return ci::set_error(sim->ctx, ci::to_status(st.error().code), std::string(fn) + ": " + st.error().message);
  }
  sim->pose = std::move(pose).value();
  sim->rig_dirty = true;
  return SVX_OK;
}

svx_status need_rig(svx_simulator* sim, const char* fn) {
  if (sim->rig != nullptr) return SVX_OK;
  return ci::set_error(sim->ctx, SVX_ERROR_INVALID_ARGUMENT,
                       std::string(fn) + ": the simulator has no rig (svx_simulator_desc.rig was NULL): the body "
                                         "can only be scanned in its rest pose");
}

// svx_simulator_set_pose_json / _file: NULL goes back to the rest pose; otherwise `load(arg)` is the pose.
template <class Load>
svx_status set_pose_from(svx_simulator* sim, const char* fn, const char* arg, Load&& load) {
  return ci::guard(sim ? sim->ctx : nullptr, fn, [&]() -> svx_status {
    if (sim == nullptr) return ci::null_arg(nullptr, fn, "sim");
    if (svx_status st = need_rig(sim, fn); st != SVX_OK) return st;
    if (arg == nullptr) {
      sim->pose = Pose{};
      sim->rig_dirty = true;
      return SVX_OK;
    }
    return set_pose(sim, fn, load(arg));
  });
}

}  // namespace

extern "C" {

SVX_API svx_status svx_rig_load(svx_context* ctx, const char* path, svx_rig** out_rig) {
  return ci::load_handle(ctx, "svx_rig_load", path, "path", out_rig, "out_rig", &svx_rig::rig,
                         [](const char* p) { return load_rig_spec(p); });
}

SVX_API svx_status svx_rig_destroy(svx_rig* rig) {
  return ci::destroy_shared_handle(rig, "svx_rig_destroy", "rig");
}

SVX_API svx_status svx_rig_joint_count(svx_rig* rig, uint32_t* out_count) {
  constexpr const char* fn = "svx_rig_joint_count";
  return ci::guard(rig ? rig->ctx : nullptr, fn, [&]() -> svx_status {
    if (rig == nullptr) return ci::null_arg(nullptr, fn, "rig");
    if (out_count == nullptr) return ci::null_arg(rig->ctx, fn, "out_count");
    *out_count = uint32_t(rig->rig.skeleton.joints.size());
    return SVX_OK;
  });
}

SVX_API svx_status svx_rig_joint_name(svx_rig* rig, uint32_t index, char* buffer, size_t buffer_size) {
  constexpr const char* fn = "svx_rig_joint_name";
  return ci::guard(rig ? rig->ctx : nullptr, fn, [&]() -> svx_status {
    if (rig == nullptr) return ci::null_arg(nullptr, fn, "rig");
    if (buffer == nullptr) return ci::null_arg(rig->ctx, fn, "buffer");
    const auto& joints = rig->rig.skeleton.joints;
    if (index >= joints.size()) {
      return ci::set_error(rig->ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(fn) + ": joint index " + std::to_string(index) +
                                                                     " out of range (the rig has " + std::to_string(joints.size()) + ")");
    }
    const std::string& name = joints[index].name;
    if (buffer_size < name.size() + 1) {
      return ci::set_error(rig->ctx, SVX_ERROR_BUFFER_TOO_SMALL, std::string(fn) + ": needs " + std::to_string(name.size() + 1) +
                                                                     " bytes, buffer_size is " + std::to_string(buffer_size));
    }
    std::memcpy(buffer, name.c_str(), name.size() + 1);
    return SVX_OK;
  });
}

SVX_API svx_status svx_simulator_set_pose_json(svx_simulator* sim, const char* json) {
  return set_pose_from(sim, "svx_simulator_set_pose_json", json,
                       [](const char* j) { return parse_pose_json(j, "pose JSON"); });
}

SVX_API svx_status svx_simulator_set_pose_file(svx_simulator* sim, const char* path) {
  // a path or a shipped pose's name
  return set_pose_from(sim, "svx_simulator_set_pose_file", path, [](const char* p) { return load_pose_spec(p); });
}

SVX_API svx_status svx_simulator_set_breath(svx_simulator* sim, double phase, svx_breath_model model) {
  constexpr const char* fn = "svx_simulator_set_breath";
  return ci::guard(sim ? sim->ctx : nullptr, fn, [&]() -> svx_status {
    if (sim == nullptr) return ci::null_arg(nullptr, fn, "sim");
    if (!std::isfinite(phase)) {
      return ci::set_error(sim->ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(fn) + ": phase must be finite (NaN/Inf given)");
    }
    if (ci::enum_value(model) < SVX_BREATH_ORGAN_MOTION || ci::enum_value(model) > SVX_BREATH_NONE) {
      return ci::set_error(sim->ctx, SVX_ERROR_INVALID_ARGUMENT,
                           std::string(fn) + ": model " + std::to_string(ci::enum_value(model)) + " is not an svx_breath_model (0..2)");
    }
    if (svx_status st = need_rig(sim, fn); st != SVX_OK) return st;
    sim->breath_phase = phase;
    sim->breath_model = model;
    sim->rig_dirty = true;
    return SVX_OK;
  });
}

SVX_API svx_status svx_simulator_set_mapping(svx_simulator* sim, svx_mapping_mode mode) {
  constexpr const char* fn = "svx_simulator_set_mapping";
  return ci::guard(sim ? sim->ctx : nullptr, fn, [&]() -> svx_status {
    if (sim == nullptr) return ci::null_arg(nullptr, fn, "sim");
    if (ci::enum_value(mode) < SVX_MAPPING_IDENTITY || ci::enum_value(mode) > SVX_MAPPING_INVERSE) {
      return ci::set_error(sim->ctx, SVX_ERROR_INVALID_ARGUMENT,
                           std::string(fn) + ": mode " + std::to_string(ci::enum_value(mode)) + " is not an svx_mapping_mode (0..3)");
    }
    sim->mapping = mode;
    sim->rig_dirty = true;
    return SVX_OK;
  });
}

}  // extern "C"
