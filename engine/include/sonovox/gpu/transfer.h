#pragma once
// Host <-> buffer copies. A host-visible buffer is a memcpy; a device-local one goes through a
// temporary host-visible staging buffer (at most 64 MiB at a time) and vkCmdCopyBuffer, submitted and
// waited for before returning. Any byte size and offset is fine (vkCmdCopyBuffer has no 4-byte rule).
// The upload ends with a barrier, so later submissions on the queue see the data; the readback starts
// with one, so it sees what earlier submissions wrote.
#include <cstddef>
#include <span>

#include <vulkan/vulkan.h>

#include "sonovox/result.h"

namespace sonovox::gpu {

class Buffer;
class Context;

// InvalidArgument when [offset, offset + size) does not lie inside the buffer.
Status upload(Context& ctx, Buffer& dst, const void* data, VkDeviceSize size, VkDeviceSize dst_offset = 0);
Status readback(Context& ctx, const Buffer& src, void* data, VkDeviceSize size, VkDeviceSize src_offset = 0);

template <class T>
Status upload(Context& ctx, Buffer& dst, std::span<const T> values, VkDeviceSize dst_offset = 0) {
  return upload(ctx, dst, values.data(), values.size_bytes(), dst_offset);
}
template <class T>
Status readback(Context& ctx, const Buffer& src, std::span<T> values, VkDeviceSize src_offset = 0) {
  return readback(ctx, src, values.data(), values.size_bytes(), src_offset);
}

}  // namespace sonovox::gpu
