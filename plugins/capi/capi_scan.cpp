// C ABI: probes, placements, the simulator (scans into CPU buffers or a host VkImage), timings, slices.
#include <chrono>
#include <cstddef>
#include <type_traits>

#include "capi_internal.h"

namespace ci = sonovox::capi_internal;
namespace sg = sonovox::gpu;
using namespace sonovox;

namespace sonovox::capi_internal {

// A 0.1 host's svx_probe_desc ends before `bandwidth` (added in 0.2): it still works, with the preset's.
const size_t kProbeDescV1Size = offsetof(svx_probe_desc, bandwidth);

svx_probe_desc from_probe(const ProbeDesc& p) {
  svx_probe_desc d{};
  d.struct_size = sizeof d;
  d.type = static_cast<svx_probe_type>(int(p.type));
  d.radius_mm = p.radius_mm;
  d.field_of_view_deg = p.field_of_view_deg;
  d.width_mm = p.width_mm;
  d.aperture_mm = p.aperture_mm;
  d.depth_mm = p.depth_mm;
  d.frequency_mhz = p.frequency_mhz;
  d.gain_db = p.gain_db;
  std::copy(p.tgc_db.begin(), p.tgc_db.end(), d.tgc_db);
  d.dynamic_range_db = p.dynamic_range_db;
  d.focal_depth_mm = p.focal_depth_mm;
  d.slice_thickness_mm = p.slice_thickness_mm;
  d.lines = p.lines;
  d.samples = p.samples;
  d.elevation_samples = p.elevation_samples;
  d.seed = p.seed;
  d.image_width = p.image_width;
  d.image_height = p.image_height;
  d.bandwidth = p.bandwidth;
  return d;
}

svx_status to_probe(svx_context* ctx, const char* fn, const svx_probe_desc* in, ProbeDesc& p) {
  svx_probe_desc d{};
  if (svx_status st = read_desc(ctx, fn, "probe", in, from_probe(probe_preset(ProbeType::Convex)), d, kProbeDescV1Size);
      st != SVX_OK) {
    return st;
  }
  if (ci::enum_value(d.type) < SVX_PROBE_CONVEX || ci::enum_value(d.type) > SVX_PROBE_PHASED) {
    return set_error(ctx, SVX_ERROR_INVALID_ARGUMENT,
                     std::string(fn) + ": probe->type " + std::to_string(ci::enum_value(d.type)) + " is not an svx_probe_type (0..2)");
  }
  p.type = static_cast<ProbeType>(int(d.type));
  if (in->struct_size < sizeof(svx_probe_desc)) d.bandwidth = probe_preset(p.type).bandwidth;  // a 0.1 host
  p.radius_mm = d.radius_mm;
  p.field_of_view_deg = d.field_of_view_deg;
  p.width_mm = d.width_mm;
  p.aperture_mm = d.aperture_mm;
  p.depth_mm = d.depth_mm;
  p.frequency_mhz = d.frequency_mhz;
  p.gain_db = d.gain_db;
  std::copy(d.tgc_db, d.tgc_db + 8, p.tgc_db.begin());
  p.dynamic_range_db = d.dynamic_range_db;
  p.focal_depth_mm = d.focal_depth_mm;
  p.slice_thickness_mm = d.slice_thickness_mm;
  p.lines = d.lines;
  p.samples = d.samples;
  p.elevation_samples = d.elevation_samples;
  p.seed = d.seed;
  p.image_width = d.image_width;
  p.image_height = d.image_height;
  p.bandwidth = d.bandwidth;
  if (Status st = validate(p); !st) return set_error(ctx, st.error().code == ErrorCode::InvalidArgument
                                                               ? SVX_ERROR_INVALID_ARGUMENT : to_status(st.error().code),
                                                       std::string(fn) + ": probe: " + st.error().message);
  return SVX_OK;
}

svx_status to_placement(svx_context* ctx, const char* fn, const svx_placement* in, ProbePlacement& out, bool& snap) {
  svx_placement defaults{};
  svx_placement_init(&defaults);
  svx_placement d{};
  if (svx_status st = read_desc(ctx, fn, "placement", in, defaults, d); st != SVX_OK) return st;
  if (d.flags & ~SVX_PLACEMENT_SNAP_TO_SKIN) {
    return set_error(ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(fn) + ": placement->flags has unknown bits");
  }
  snap = (d.flags & SVX_PLACEMENT_SNAP_TO_SKIN) != 0;
  out.position_mm = {d.position_mm[0], d.position_mm[1], d.position_mm[2]};
  out.beam = {d.beam[0], d.beam[1], d.beam[2]};
  out.lateral = {d.lateral[0], d.lateral[1], d.lateral[2]};
  if (Status st = validate(out); !st) return set_error(ctx, to_status(st.error().code), std::string(fn) + ": placement: " + st.error().message);
  return SVX_OK;
}

}  // namespace sonovox::capi_internal

namespace {

using Clock = std::chrono::steady_clock;

// Non-dispatchable Vulkan handles travel as uint64_t (pointers on 64-bit builds, integers on 32-bit).
template <class Handle>
Handle vk_handle(uint64_t v) {
  if constexpr (std::is_pointer_v<Handle>) {
    return reinterpret_cast<Handle>(static_cast<uintptr_t>(v));
  } else {
    return Handle(v);
  }
}
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

svx_status check_size(svx_context* ctx, const char* fn, const char* what, size_t have, size_t need) {
  if (have >= need) return SVX_OK;
  return ci::set_error(ctx, SVX_ERROR_BUFFER_TOO_SMALL, std::string(fn) + ": out->" + what + " holds " + std::to_string(have) +
                                                            " elements, the frame needs " + std::to_string(need));
}

svx_frame_info frame_info(const UltrasoundFrame& f) {
  svx_frame_info i{};
  i.struct_size = sizeof i;
  i.width = f.width;
  i.height = f.height;
  i.lines = f.lines;
  i.samples = f.samples;
  auto put = [](double* dst, const glm::dvec3& v) { dst[0] = v.x; dst[1] = v.y; dst[2] = v.z; };
  put(i.position_mm, f.frame.position_mm);
  put(i.beam, f.frame.beam);
  put(i.lateral, f.frame.lateral);
  put(i.elevation, f.frame.elevation);
  i.mm_per_px = f.fan.mm_per_px;
  for (int k = 0; k < 2; ++k) {
    i.apex_px[k] = f.fan.apex_px[k];
    i.radius_px[k] = f.fan.radius_px[k];
    i.angle_deg[k] = f.fan.angle_deg[k];
    i.x_px[k] = f.fan.x_px[k];
    i.y_px[k] = f.fan.y_px[k];
  }
  i.gpu_ms_total = f.total_gpu_ms();
  return i;
}

// The common part of both scan entry points: validate, snap, scan, fill the caller's buffers.
svx_status scan_common(svx_simulator* sim, const char* fn, const svx_probe_desc* probe_in, const svx_placement* at_in,
                       const svx_scan_output* out_in, UltrasoundFrame& frame) {
  svx_context* ctx = sim->ctx;
  const auto t0 = Clock::now();
  ProbeDesc probe;
  if (svx_status st = ci::to_probe(ctx, fn, probe_in, probe); st != SVX_OK) return st;
  ProbePlacement at;
  bool snap = false;
  if (svx_status st = ci::to_placement(ctx, fn, at_in, at, snap); st != SVX_OK) return st;
  svx_scan_output out{};
  if (out_in != nullptr) {
    svx_scan_output defaults{};
    svx_scan_output_init(&defaults);
    if (svx_status st = ci::read_desc(ctx, fn, "out", out_in, defaults, out); st != SVX_OK) return st;
    const size_t px = size_t(probe.image_width) * probe.image_height;
    const size_t bins = size_t(probe.lines) * probe.samples;
    if (out.image) { if (svx_status st = check_size(ctx, fn, "image_size", out.image_size, px); st != SVX_OK) return st; }
    if (out.labels) { if (svx_status st = check_size(ctx, fn, "labels_size", out.labels_size, px); st != SVX_OK) return st; }
    if (out.mask) { if (svx_status st = check_size(ctx, fn, "mask_size", out.mask_size, px); st != SVX_OK) return st; }
    if (out.envelope) { if (svx_status st = check_size(ctx, fn, "envelope_size", out.envelope_size, bins); st != SVX_OK) return st; }
    if (out.info && out.info->struct_size < sizeof(svx_frame_info)) {
      return ci::set_error(ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(fn) + ": out->info->struct_size too small");
    }
  }
  if (Status st = ci::apply_body_state(*sim); !st) return ci::set_error(ctx, ci::to_status(st.error().code), std::string(fn) + ": " + st.error().message);
  if (snap) {
    auto snapped = ci::snap_posed(*sim, at, 1000.0);
    if (!snapped) return ci::set_error(ctx, ci::to_status(snapped.error().code), std::string(fn) + ": " + snapped.error().message);
    at = *snapped;
  }
  auto f = sim->session->scan(probe, at, {.read_envelope = out.envelope != nullptr});
  if (!f) return ci::set_error(ctx, ci::to_status(f.error().code), std::string(fn) + ": " + f.error().message);
  frame = std::move(f).value();
  if (out.image) std::copy(frame.image.begin(), frame.image.end(), out.image);
  if (out.labels) std::copy(frame.labels.begin(), frame.labels.end(), out.labels);
  if (out.mask) std::copy(frame.mask.begin(), frame.mask.end(), out.mask);
  if (out.envelope) std::copy(frame.envelope.begin(), frame.envelope.end(), out.envelope);
  if (out.info) (void)ci::write_out(ctx, fn, "out->info", out.info, frame_info(frame));
  sim->stages.clear();
  for (const StageTime& s : frame.stages) sim->stages.emplace_back(s.stage, s.gpu_ms);
  sim->stages.emplace_back("host_scan", ms_since(t0));
  return SVX_OK;
}

bool is_layout(int32_t v, bool as_target) {
  if (v == VK_IMAGE_LAYOUT_UNDEFINED || v == VK_IMAGE_LAYOUT_PREINITIALIZED) return !as_target;
  return (v >= VK_IMAGE_LAYOUT_GENERAL && v <= VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL) ||
         v == VK_IMAGE_LAYOUT_PRESENT_SRC_KHR || v == VK_IMAGE_LAYOUT_SHARED_PRESENT_KHR ||
         v == VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL || v == VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL;
}

// Staging buffer (gray or RGBA) -> barrier -> copy -> barrier, submitted on the context's queue.
svx_status copy_into_image(svx_simulator* sim, const char* fn, const svx_vulkan_image_target& t, const UltrasoundFrame& frame) {
  svx_context* ctx = sim->ctx;
  sg::Context& g = *ctx->gpu;
  auto err = [&](const Error& e) { return ci::set_error(ctx, ci::to_status(e.code), std::string(fn) + ": " + e.message); };
  if (!sim->copy_pool) {
    auto pool = sg::CommandPool::create(g, false);
    if (!pool) return err(pool.error());
    auto cmd = pool->allocate();
    if (!cmd) return err(cmd.error());
    auto fence = sg::Fence::create(g);
    if (!fence) return err(fence.error());
    sim->copy_pool = std::move(*pool);
    sim->copy_cmd = *cmd;
    sim->copy_fence = std::move(*fence);
  }
  if (sim->copy_pending) {  // the previous copy still reads the staging buffer
    if (Status st = sim->copy_fence.wait(); !st) return err(st.error());
    if (Status st = sim->copy_fence.reset(); !st) return err(st.error());
    sim->copy_pending = false;
  }
  const uint32_t bpp = t.format == SVX_IMAGE_R8_UNORM ? 1 : 4;
  const VkDeviceSize bytes = VkDeviceSize(frame.width) * frame.height * bpp;
  if (!sim->copy_staging || sim->copy_staging.size() != bytes) {
    sim->copy_staging = sg::Buffer{};
    auto buf = sg::Buffer::create(g, {.size = bytes, .usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                      .memory = sg::MemoryKind::HostVisible, .debug_name = "capi image staging"});
    if (!buf) return err(buf.error());
    sim->copy_staging = std::move(*buf);
  }
  auto* dst = static_cast<uint8_t*>(sim->copy_staging.mapped());
  if (bpp == 1) {
    std::copy(frame.image.begin(), frame.image.end(), dst);
  } else {
    for (size_t i = 0; i < frame.image.size(); ++i) {
      dst[4 * i + 0] = dst[4 * i + 1] = dst[4 * i + 2] = frame.image[i];
      dst[4 * i + 3] = 255;
    }
  }
  VkCommandBuffer cmd = sim->copy_cmd;
  if (vkResetCommandBuffer(cmd, 0) != VK_SUCCESS) return err(fail(ErrorCode::Internal, "vkResetCommandBuffer failed"));
  if (Status st = sg::begin(cmd); !st) return err(st.error());
  const VkImage image = vk_handle<VkImage>(t.image);
  VkImageMemoryBarrier to_dst{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  to_dst.srcAccessMask = t.old_layout == VK_IMAGE_LAYOUT_UNDEFINED ? 0 : VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  to_dst.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  to_dst.oldLayout = static_cast<VkImageLayout>(t.old_layout);
  to_dst.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  to_dst.srcQueueFamilyIndex = to_dst.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  to_dst.image = image;
  to_dst.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr,
                       1, &to_dst);
  VkBufferImageCopy region{};
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {frame.width, frame.height, 1};
  vkCmdCopyBufferToImage(cmd, sim->copy_staging.handle(), image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
  VkImageMemoryBarrier to_final = to_dst;
  to_final.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  to_final.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  to_final.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  to_final.newLayout = static_cast<VkImageLayout>(t.new_layout);
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0, nullptr,
                       1, &to_final);
  if (Status st = sg::end(cmd); !st) return err(st.error());
  const VkSemaphore wait = vk_handle<VkSemaphore>(t.wait_semaphore);
  const VkSemaphore signal = vk_handle<VkSemaphore>(t.signal_semaphore);
  const VkPipelineStageFlags wait_stage = t.wait_stage_mask != 0 ? t.wait_stage_mask : VkPipelineStageFlags(VK_PIPELINE_STAGE_ALL_COMMANDS_BIT);
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.waitSemaphoreCount = wait != VK_NULL_HANDLE ? 1 : 0;
  si.pWaitSemaphores = &wait;
  si.pWaitDstStageMask = &wait_stage;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  si.signalSemaphoreCount = signal != VK_NULL_HANDLE ? 1 : 0;
  si.pSignalSemaphores = &signal;
  const VkResult r = gpu::queue_submit(g.queue(), 1, &si, sim->copy_fence.handle());
  if (r == VK_ERROR_DEVICE_LOST) return ci::set_error(ctx, SVX_ERROR_DEVICE_LOST, std::string(fn) + ": vkQueueSubmit: device lost");
  if (r != VK_SUCCESS) {
    return ci::set_error(ctx, SVX_ERROR_INTERNAL, std::string(fn) + ": vkQueueSubmit failed (VkResult " + std::to_string(int(r)) + ")");
  }
  sim->copy_pending = true;
  return SVX_OK;
}

}  // namespace

extern "C" {

SVX_API svx_status svx_probe_preset(svx_probe_type type, svx_probe_desc* desc) {
  constexpr const char* fn = "svx_probe_preset";
  return ci::guard(nullptr, fn, [&]() -> svx_status {
    if (desc == nullptr) return ci::null_arg(nullptr, fn, "desc");
    if (ci::enum_value(type) < SVX_PROBE_CONVEX || ci::enum_value(type) > SVX_PROBE_PHASED) {
      return ci::set_error(nullptr, SVX_ERROR_INVALID_ARGUMENT,
                           std::string(fn) + ": type " + std::to_string(ci::enum_value(type)) + " is not an svx_probe_type (0..2)");
    }
    return ci::write_out(nullptr, fn, "desc", desc, ci::from_probe(probe_preset(static_cast<ProbeType>(int(type)))),
                         ci::kProbeDescV1Size);
  });
}

SVX_API svx_status svx_placement_init(svx_placement* p) {
  if (p == nullptr) return ci::null_arg(nullptr, "svx_placement_init", "placement");
  *p = svx_placement{};
  p->struct_size = sizeof *p;
  p->beam[2] = -1.0;
  p->lateral[0] = 1.0;
  return SVX_OK;
}

SVX_API svx_status svx_scan_output_init(svx_scan_output* out) {
  if (out == nullptr) return ci::null_arg(nullptr, "svx_scan_output_init", "out");
  *out = svx_scan_output{};
  out->struct_size = sizeof *out;
  return SVX_OK;
}

SVX_API svx_status svx_vulkan_image_target_init(svx_vulkan_image_target* t) {
  if (t == nullptr) return ci::null_arg(nullptr, "svx_vulkan_image_target_init", "target");
  *t = svx_vulkan_image_target{};
  t->struct_size = sizeof *t;
  t->format = SVX_IMAGE_R8_UNORM;
  t->old_layout = VK_IMAGE_LAYOUT_UNDEFINED;
  t->new_layout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
  return SVX_OK;
}

SVX_API svx_status svx_simulator_desc_init(svx_simulator_desc* desc) {
  if (desc == nullptr) return ci::null_arg(nullptr, "svx_simulator_desc_init", "desc");
  *desc = svx_simulator_desc{};
  desc->struct_size = sizeof *desc;
  desc->mapping = SVX_MAPPING_INVERSE;
  return SVX_OK;
}

SVX_API svx_status svx_slice_desc_init(svx_slice_desc* desc) {
  if (desc == nullptr) return ci::null_arg(nullptr, "svx_slice_desc_init", "desc");
  *desc = svx_slice_desc{};
  desc->struct_size = sizeof *desc;
  desc->width_px = desc->height_px = 256;
  desc->normal[0] = 1.0;
  desc->up[2] = 1.0;
  desc->pixel_mm = 1.0;
  return SVX_OK;
}

SVX_API svx_status svx_simulator_create(svx_context* ctx, const svx_simulator_desc* desc_in, svx_simulator** out_sim) {
  constexpr const char* fn = "svx_simulator_create";
  return ci::guard(ctx, fn, [&]() -> svx_status {
    if (ctx == nullptr) return ci::null_arg(nullptr, fn, "ctx");
    if (out_sim == nullptr) return ci::null_arg(ctx, fn, "out_sim");
    *out_sim = nullptr;
    svx_simulator_desc defaults{};
    svx_simulator_desc_init(&defaults);
    svx_simulator_desc d{};
    if (svx_status st = ci::read_desc(ctx, fn, "desc", desc_in, defaults, d); st != SVX_OK) return st;
    if (d.body == nullptr) return ci::null_arg(ctx, fn, "desc->body");
    if (d.body->ctx != ctx || (d.rig != nullptr && d.rig->ctx != ctx)) {
      return ci::set_error(ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(fn) + ": desc->body/rig belong to another context");
    }
    if (ci::enum_value(d.mapping) < SVX_MAPPING_IDENTITY || ci::enum_value(d.mapping) > SVX_MAPPING_INVERSE) {
      return ci::set_error(ctx, SVX_ERROR_INVALID_ARGUMENT,
                           std::string(fn) + ": desc->mapping " + std::to_string(ci::enum_value(d.mapping)) + " is not an svx_mapping_mode (0..3)");
    }
    auto session = ScanSession::create(*ctx->gpu, d.body->volume);
    if (!session) return ci::set_error(ctx, ci::to_status(session.error().code), std::string(fn) + ": " + session.error().message);
    auto sim = std::make_unique<svx_simulator>();
    sim->ctx = ctx;
    sim->body = d.body;
    sim->rig = d.rig;
    sim->mapping = d.mapping;
    sim->session.emplace(std::move(session).value());
    *out_sim = sim.release();
    ++ctx->live_handles;
    if (d.body != nullptr) ++d.body->users;
    if (d.rig != nullptr) ++d.rig->users;
    return SVX_OK;
  });
}

SVX_API svx_status svx_simulator_destroy(svx_simulator* sim) {
  return ci::guard(sim ? sim->ctx : nullptr, "svx_simulator_destroy", [&]() -> svx_status {
    if (sim == nullptr) return SVX_OK;
    --sim->ctx->live_handles;
    if (sim->body != nullptr) --sim->body->users;
    if (sim->rig != nullptr) --sim->rig->users;
    delete sim;
    return SVX_OK;
  });
}

SVX_API svx_status svx_simulator_snap_to_skin(svx_simulator* sim, const svx_placement* in, double search_mm,
                                              svx_placement* out) {
  constexpr const char* fn = "svx_simulator_snap_to_skin";
  return ci::guard(sim ? sim->ctx : nullptr, fn, [&]() -> svx_status {
    if (sim == nullptr) return ci::null_arg(nullptr, fn, "sim");
    ProbePlacement at;
    bool snap = false;
    if (svx_status st = ci::to_placement(sim->ctx, fn, in, at, snap); st != SVX_OK) return st;
    if (out == nullptr) return ci::null_arg(sim->ctx, fn, "out");
    if (std::isnan(search_mm)) return ci::set_error(sim->ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(fn) + ": search_mm is NaN");
    auto snapped = ci::snap_posed(*sim, at, search_mm > 0 ? std::min(search_mm, 1e5) : 1000.0);
    if (!snapped) return ci::set_error(sim->ctx, ci::to_status(snapped.error().code), std::string(fn) + ": " + snapped.error().message);
    svx_placement p{};
    p.struct_size = sizeof p;
    p.flags = 0;
    for (int k = 0; k < 3; ++k) {
      p.position_mm[k] = snapped->position_mm[k];
      p.beam[k] = snapped->beam[k];
      p.lateral[k] = snapped->lateral[k];
    }
    return ci::write_out(sim->ctx, fn, "out", out, p);
  });
}

SVX_API svx_status svx_simulator_scan(svx_simulator* sim, const svx_probe_desc* probe, const svx_placement* placement,
                                      const svx_scan_output* out) {
  constexpr const char* fn = "svx_simulator_scan";
  return ci::guard(sim ? sim->ctx : nullptr, fn, [&]() -> svx_status {
    if (sim == nullptr) return ci::null_arg(nullptr, fn, "sim");
    UltrasoundFrame frame;
    return scan_common(sim, fn, probe, placement, out, frame);
  });
}

SVX_API svx_status svx_simulator_scan_to_vulkan_image(svx_simulator* sim, const svx_probe_desc* probe,
                                                      const svx_placement* placement,
                                                      const svx_vulkan_image_target* target_in,
                                                      const svx_scan_output* out) {
  constexpr const char* fn = "svx_simulator_scan_to_vulkan_image";
  return ci::guard(sim ? sim->ctx : nullptr, fn, [&]() -> svx_status {
    if (sim == nullptr) return ci::null_arg(nullptr, fn, "sim");
    svx_context* ctx = sim->ctx;
    svx_vulkan_image_target defaults{};
    svx_vulkan_image_target_init(&defaults);
    svx_vulkan_image_target t{};
    if (svx_status st = ci::read_desc(ctx, fn, "target", target_in, defaults, t); st != SVX_OK) return st;
    if (!ctx->gpu->borrowed()) {
      return ci::set_error(ctx, SVX_ERROR_INVALID_ARGUMENT,
                           std::string(fn) + ": the context owns its device, so no host VkImage can belong to it: create "
                                             "the context with svx_context_desc.vulkan (the host's device)");
    }
    if (t.image == 0) return ci::null_arg(ctx, fn, "target->image");
    if (ci::enum_value(t.format) != SVX_IMAGE_R8_UNORM && ci::enum_value(t.format) != SVX_IMAGE_RGBA8_UNORM) {
      return ci::set_error(ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(fn) + ": target->format " +
                                                                std::to_string(ci::enum_value(t.format)) +
                                                                " is not an svx_image_format (0..1)");
    }
    if (!is_layout(t.old_layout, false) || !is_layout(t.new_layout, true)) {
      return ci::set_error(ctx, SVX_ERROR_INVALID_ARGUMENT,
                           std::string(fn) + ": target->old_layout " + std::to_string(t.old_layout) + " / new_layout " +
                               std::to_string(t.new_layout) + ": not a usable VkImageLayout (new_layout may not be UNDEFINED "
                                                              "or PREINITIALIZED)");
    }
    ProbeDesc p;
    if (svx_status st = ci::to_probe(ctx, fn, probe, p); st != SVX_OK) return st;
    if (t.width != p.image_width || t.height != p.image_height) {
      return ci::set_error(ctx, SVX_ERROR_INVALID_ARGUMENT,
                           std::string(fn) + ": target is " + std::to_string(t.width) + "x" + std::to_string(t.height) +
                               " but the probe's image is " + std::to_string(p.image_width) + "x" + std::to_string(p.image_height));
    }
    UltrasoundFrame frame;
    if (svx_status st = scan_common(sim, fn, probe, placement, out, frame); st != SVX_OK) return st;
    const auto t0 = Clock::now();
    if (svx_status st = copy_into_image(sim, fn, t, frame); st != SVX_OK) return st;
    sim->stages.emplace_back("host_image_copy", ms_since(t0));
    return SVX_OK;
  });
}

SVX_API svx_status svx_simulator_stage_count(svx_simulator* sim, uint32_t* out_count) {
  constexpr const char* fn = "svx_simulator_stage_count";
  return ci::guard(sim ? sim->ctx : nullptr, fn, [&]() -> svx_status {
    if (sim == nullptr) return ci::null_arg(nullptr, fn, "sim");
    if (out_count == nullptr) return ci::null_arg(sim->ctx, fn, "out_count");
    *out_count = uint32_t(sim->stages.size());
    return SVX_OK;
  });
}

SVX_API svx_status svx_simulator_stage(svx_simulator* sim, uint32_t index, const char** out_name, double* out_ms) {
  constexpr const char* fn = "svx_simulator_stage";
  return ci::guard(sim ? sim->ctx : nullptr, fn, [&]() -> svx_status {
    if (sim == nullptr) return ci::null_arg(nullptr, fn, "sim");
    if (out_name == nullptr && out_ms == nullptr) return ci::null_arg(sim->ctx, fn, "out_name and out_ms");
    if (index >= sim->stages.size()) {
      return ci::set_error(sim->ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(fn) + ": index " + std::to_string(index) +
                                                                     " out of range (" + std::to_string(sim->stages.size()) + " stages)");
    }
    if (out_name) *out_name = sim->stages[index].first.c_str();
    if (out_ms) *out_ms = sim->stages[index].second;
    return SVX_OK;
  });
}

SVX_API svx_status svx_simulator_slice(svx_simulator* sim, const svx_slice_desc* desc_in, uint8_t* labels, size_t labels_size) {
  constexpr const char* fn = "svx_simulator_slice";
  return ci::guard(sim ? sim->ctx : nullptr, fn, [&]() -> svx_status {
    if (sim == nullptr) return ci::null_arg(nullptr, fn, "sim");
    svx_context* ctx = sim->ctx;
    svx_slice_desc defaults{};
    svx_slice_desc_init(&defaults);
    svx_slice_desc d{};
    if (svx_status st = ci::read_desc(ctx, fn, "desc", desc_in, defaults, d); st != SVX_OK) return st;
    if (labels == nullptr) return ci::null_arg(ctx, fn, "labels");
    if (d.width_px == 0 || d.height_px == 0 || d.width_px > 16384 || d.height_px > 16384) {
      return ci::set_error(ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(fn) + ": desc->width_px/height_px must be in 1..16384");
    }
    SliceDesc s;
    s.origin_mm = {d.origin_mm[0], d.origin_mm[1], d.origin_mm[2]};
    s.normal = {d.normal[0], d.normal[1], d.normal[2]};
    s.up = {d.up[0], d.up[1], d.up[2]};
    s.width_px = int(d.width_px);
    s.height_px = int(d.height_px);
    s.pixel_mm = d.pixel_mm;
    if (Status st = validate(s); !st) return ci::set_error(ctx, ci::to_status(st.error().code), std::string(fn) + ": " + st.error().message);
    const size_t need = size_t(d.width_px) * d.height_px;
    if (labels_size < need) {
      return ci::set_error(ctx, SVX_ERROR_BUFFER_TOO_SMALL, std::string(fn) + ": labels_size " + std::to_string(labels_size) +
                                                                " < width * height = " + std::to_string(need));
    }
    PointMapFn map;
    if (Status st = ci::slice_point_map(*sim, map); !st) return ci::set_error(ctx, ci::to_status(st.error().code), std::string(fn) + ": " + st.error().message);
    auto img = sample_slice(sim->body->volume, s, map);
    if (!img) return ci::set_error(ctx, ci::to_status(img.error().code), std::string(fn) + ": " + img.error().message);
    std::copy(img->labels.begin(), img->labels.end(), labels);
    return SVX_OK;
  });
}

}  // extern "C"
