// Buffer: creation (memory-type choice, mapping, device address), wrapping, moves.
#include "sonovox/gpu/buffer.h"
#include "sonovox/gpu/fault.h"

#include <atomic>
#include <string>
#include <utility>

#include "sonovox/gpu/context.h"
#include "vk_util.h"

namespace sonovox::gpu {
namespace {
uint64_t next_serial() {
  static std::atomic<uint64_t> counter{0};
  return ++counter;
}

std::string describe(const BufferDesc& desc) {
  std::string s = desc.debug_name != nullptr ? std::string("'") + desc.debug_name + "', " : std::string();
  s += std::to_string(desc.size) + " bytes, ";
  s += desc.memory == MemoryKind::HostVisible ? "host-visible" : "device-local";
  return s;
}

}  // namespace

Result<Buffer> Buffer::create(const Context& ctx, const BufferDesc& desc) {
  if (desc.size == 0) return fail(ErrorCode::InvalidArgument, "Buffer::create: size is 0 (", describe(desc), ")");
  const uint64_t max_alloc = ctx.limits().max_memory_allocation_size;
  if (max_alloc != 0 && desc.size > max_alloc) {
    return fail(ErrorCode::OutOfMemory, "Buffer::create: ", describe(desc), " exceeds the device's ",
                "maxMemoryAllocationSize of ", max_alloc, " bytes");
  }
  if (desc.device_address && !ctx.features().buffer_device_address) {
    return fail(ErrorCode::Unsupported, "Buffer::create: a device address was requested (", describe(desc),
                ") but bufferDeviceAddress is not enabled on '", ctx.info().name, "'");
  }
  const VkDevice device = ctx.device();
  Buffer buf;
  SVX_TRY(buf.create_handle(device, desc.size, desc, desc.memory, nullptr, describe(desc)));

  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(device, buf.s_->buffer, &req);
  const bool host = desc.memory == MemoryKind::HostVisible;
  const VkMemoryPropertyFlags required =
      host ? (VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)
           : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
  // Host buffers mostly serve readback: cached memory makes the CPU reads fast.
  const VkMemoryPropertyFlags preferred = host ? VK_MEMORY_PROPERTY_HOST_CACHED_BIT : 0;
  uint32_t type = find_memory_type(ctx.memory_properties(), req.memoryTypeBits, required, preferred);
  if (type == UINT32_MAX && !host) {
    type = find_memory_type(ctx.memory_properties(), req.memoryTypeBits, 0, 0);  // no device-local type: any
  }
  if (type == UINT32_MAX) {
    return fail(ErrorCode::Unsupported, "Buffer::create: '", ctx.info().name, "' has no memory type for ",
                describe(desc), " (memoryTypeBits 0x", std::hex, req.memoryTypeBits, ")");
  }

  VkMemoryAllocateFlagsInfo flags{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO};
  flags.flags = VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT;
  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  alloc.pNext = desc.device_address ? &flags : nullptr;
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = type;
  SVX_VK_TRY(allocate_memory(device, &alloc, &buf.s_->memory, desc.debug_name), "vkAllocateMemory (" + describe(desc) + ")");
  SVX_VK_TRY(vkBindBufferMemory(device, buf.s_->buffer, buf.s_->memory, 0), "vkBindBufferMemory");
  if (host) {
    SVX_VK_TRY(vkMapMemory(device, buf.s_->memory, 0, VK_WHOLE_SIZE, 0, &buf.s_->mapped),
               "vkMapMemory (" + describe(desc) + ")");
  }
  buf.finish(ctx, desc);
  return buf;
}

Result<Buffer> Buffer::import_host(const Context& ctx, void* host, VkDeviceSize size, const BufferDesc& desc) {
  const std::string what = std::string(desc.debug_name ? desc.debug_name : "buffer") + ", " + std::to_string(size) +
                           " bytes of host memory";
  if (!ctx.features().external_memory_host) {
    return fail(ErrorCode::Unsupported, "Buffer::import_host (", what, "): VK_EXT_external_memory_host is not enabled on '",
                ctx.info().name, "'");
  }
  if (desc.device_address && !ctx.features().buffer_device_address) {
    return fail(ErrorCode::Unsupported, "Buffer::import_host (", what, "): a device address was requested but "
                "bufferDeviceAddress is not enabled on '", ctx.info().name, "'");
  }
  const uint64_t align = ctx.limits().min_imported_host_pointer_alignment;
  if (host == nullptr || size == 0 || align == 0 || reinterpret_cast<uintptr_t>(host) % align != 0 || size % align != 0) {
    return fail(ErrorCode::InvalidArgument, "Buffer::import_host (", what, " at ", host,
                "): pointer and size must be non-zero multiples of minImportedHostPointerAlignment (", align, ")");
  }
  const VkDevice device = ctx.device();
  auto get_props = reinterpret_cast<PFN_vkGetMemoryHostPointerPropertiesEXT>(
      vkGetDeviceProcAddr(device, "vkGetMemoryHostPointerPropertiesEXT"));
  if (get_props == nullptr) {
    return fail(ErrorCode::Unsupported, "Buffer::import_host (", what, "): vkGetMemoryHostPointerPropertiesEXT is missing");
  }
  VkMemoryHostPointerPropertiesEXT host_props{VK_STRUCTURE_TYPE_MEMORY_HOST_POINTER_PROPERTIES_EXT};
  SVX_VK_TRY(get_props(device, VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT, host, &host_props),
             "vkGetMemoryHostPointerPropertiesEXT (" + what + ")");

  VkExternalMemoryBufferCreateInfo external{VK_STRUCTURE_TYPE_EXTERNAL_MEMORY_BUFFER_CREATE_INFO};
  external.handleTypes = VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT;
  Buffer buf;
  SVX_TRY(buf.create_handle(device, size, desc, MemoryKind::HostVisible, &external, what));
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(device, buf.s_->buffer, &req);
  const uint32_t type = find_memory_type(ctx.memory_properties(), req.memoryTypeBits & host_props.memoryTypeBits,
                                         VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, 0);
  if (type == UINT32_MAX || req.size > size) {
    return fail(ErrorCode::Unsupported, "Buffer::import_host (", what, "): no host-coherent memory type can hold it "
                "(buffer types 0x", std::hex, req.memoryTypeBits, ", host pointer types 0x", host_props.memoryTypeBits,
                std::dec, ", ", req.size, " bytes needed)");
  }
  VkImportMemoryHostPointerInfoEXT import{VK_STRUCTURE_TYPE_IMPORT_MEMORY_HOST_POINTER_INFO_EXT};
  import.handleType = VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT;
  import.pHostPointer = host;
  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  VkMemoryAllocateFlagsInfo flags{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO};
  flags.flags = VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT;
  import.pNext = desc.device_address ? &flags : nullptr;
  alloc.pNext = &import;
  alloc.allocationSize = size;
  alloc.memoryTypeIndex = type;
  SVX_VK_TRY(allocate_memory(device, &alloc, &buf.s_->memory, desc.debug_name), "vkAllocateMemory (import " + what + ")");
  SVX_VK_TRY(vkBindBufferMemory(device, buf.s_->buffer, buf.s_->memory, 0), "vkBindBufferMemory");
  buf.s_->mapped = host;
  buf.finish(ctx, desc);
  return buf;
}

Status Buffer::create_handle(VkDevice device, VkDeviceSize size, const BufferDesc& desc, MemoryKind kind,
                             const void* next, const std::string& what) {
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.pNext = next;
  info.size = size;
  info.usage = desc.usage | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
               (desc.device_address ? VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT : 0);
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  // The result is built as we go: its destructor frees what was made if a later step fails.
  s_ = Unique<State>(State{device, VK_NULL_HANDLE, VK_NULL_HANDLE, size, info.usage, kind, nullptr, 0,
                           Ownership::Owned, next_serial()});
  SVX_VK_TRY(vkCreateBuffer(device, &info, nullptr, &s_->buffer), "vkCreateBuffer (" + what + ")");
  return ok_status();
}

void Buffer::finish(const Context& ctx, const BufferDesc& desc) {
  if (desc.device_address) {
    VkBufferDeviceAddressInfo addr{VK_STRUCTURE_TYPE_BUFFER_DEVICE_ADDRESS_INFO};
    addr.buffer = s_->buffer;
    s_->address = vkGetBufferDeviceAddress(s_->device, &addr);
  }
  ctx.set_debug_name(VK_OBJECT_TYPE_BUFFER, reinterpret_cast<uint64_t>(s_->buffer), desc.debug_name);
  ctx.set_debug_name(VK_OBJECT_TYPE_DEVICE_MEMORY, reinterpret_cast<uint64_t>(s_->memory), desc.debug_name);
}

Buffer Buffer::wrap(VkDevice device, VkBuffer buffer, VkDeviceMemory memory, VkDeviceSize size,
                    VkBufferUsageFlags usage, MemoryKind kind, void* mapped, VkDeviceAddress address,
                    Ownership ownership) {
  Buffer b;
  b.s_ = Unique<State>(State{device, buffer, memory, size, usage, kind, mapped, address, ownership, next_serial()});
  return b;
}

void Buffer::State::destroy() const {
  // vkFreeMemory unmaps implicitly.
  if (buffer != VK_NULL_HANDLE) vkDestroyBuffer(device, buffer, nullptr);
  if (memory != VK_NULL_HANDLE) vkFreeMemory(device, memory, nullptr);
}

Buffer::Released Buffer::release() {
  const State s = s_.release();
  return {s.buffer, s.memory};
}

}  // namespace sonovox::gpu
