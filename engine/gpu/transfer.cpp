// upload() / readback(): memcpy for host-visible buffers, staging copies for device-local ones.
#include "sonovox/gpu/transfer.h"

#include <algorithm>
#include <cstring>

#include "sonovox/gpu/buffer.h"
#include "sonovox/gpu/command.h"
#include "sonovox/gpu/context.h"

namespace sonovox::gpu {
namespace {

// Bounds the staging memory of one call; larger transfers go in pieces.
constexpr VkDeviceSize kStagingChunk = 64ull << 20;

Status check_range(const Buffer& buf, const void* data, VkDeviceSize size, VkDeviceSize offset, const char* what) {
  if (!buf) return fail(ErrorCode::InvalidArgument, what, ": empty buffer");
  if (data == nullptr && size > 0) return fail(ErrorCode::InvalidArgument, what, ": null host pointer");
  if (offset > buf.size() || size > buf.size() - offset) {
    return fail(ErrorCode::InvalidArgument, what, ": bytes [", offset, ", ", offset + size,
                ") do not lie inside the ", buf.size(), "-byte buffer");
  }
  return ok_status();
}

Result<Buffer> make_staging(Context& ctx, VkDeviceSize size) {
  return Buffer::create(ctx, {.size = std::min(size, kStagingChunk),
                              .usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                              .memory = MemoryKind::HostVisible,
                              .debug_name = "sonovox staging"});
}

void barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src, VkPipelineStageFlags dst_stage,
             VkAccessFlags dst) {
  VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  b.srcAccessMask = src;
  b.dstAccessMask = dst;
  vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 1, &b, 0, nullptr, 0, nullptr);
}

}  // namespace

Status upload(Context& ctx, Buffer& dst, const void* data, VkDeviceSize size, VkDeviceSize dst_offset) {
  if (Status s = check_range(dst, data, size, dst_offset, "upload"); !s) return s;
  if (size == 0) return ok_status();
  if (dst.host_visible()) {
    std::memcpy(static_cast<char*>(dst.mapped()) + dst_offset, data, size);  // coherent: no flush
    return ok_status();
  }
  Result<Buffer> staging = make_staging(ctx, size);
  if (!staging) return staging.error();
  for (VkDeviceSize done = 0; done < size;) {
    const VkDeviceSize n = std::min(size - done, staging->size());
    std::memcpy(staging->mapped(), static_cast<const char*>(data) + done, n);
    Status s = ctx.submit_and_wait([&](VkCommandBuffer cmd) {
      // Earlier GPU work may still read or write the destination range.
      barrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT,
              VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
      const VkBufferCopy region{0, dst_offset + done, n};
      vkCmdCopyBuffer(cmd, staging->handle(), dst.handle(), 1, &region);
    });
    if (!s) return s;
    done += n;
  }
  return ok_status();
}

Status readback(Context& ctx, const Buffer& src, void* data, VkDeviceSize size, VkDeviceSize src_offset) {
  if (Status s = check_range(src, data, size, src_offset, "readback"); !s) return s;
  if (size == 0) return ok_status();
  if (src.host_visible()) {
    // The GPU writes were made host-visible by the barrier + fence wait of their submission.
    std::memcpy(data, static_cast<const char*>(src.mapped()) + src_offset, size);
    return ok_status();
  }
  Result<Buffer> staging = make_staging(ctx, size);
  if (!staging) return staging.error();
  for (VkDeviceSize done = 0; done < size;) {
    const VkDeviceSize n = std::min(size - done, staging->size());
    Status s = ctx.submit_and_wait([&](VkCommandBuffer cmd) {
      barrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
              VK_ACCESS_TRANSFER_READ_BIT);
      const VkBufferCopy region{src_offset + done, 0, n};
      vkCmdCopyBuffer(cmd, src.handle(), staging->handle(), 1, &region);
    });
    if (!s) return s;
    std::memcpy(static_cast<char*>(data) + done, staging->mapped(), n);
    done += n;
  }
  return ok_status();
}

}  // namespace sonovox::gpu
