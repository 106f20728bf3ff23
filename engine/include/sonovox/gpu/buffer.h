#pragma once
// Buffer: a VkBuffer with its own VkDeviceMemory. Move-only; destroys both unless borrowed.
//
//   auto buf = Buffer::create(ctx, {.size = n * 4, .usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT});
//
// Every buffer also gets TRANSFER_SRC | TRANSFER_DST usage so upload()/readback() work on it.
// One allocation per buffer: fine for the tens of buffers a scan needs, not for thousands.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include <vulkan/vulkan.h>

#include "sonovox/gpu/device_object.h"
#include "sonovox/gpu/ownership.h"
#include "sonovox/result.h"

namespace sonovox::gpu {

class Context;

enum class MemoryKind {
  DeviceLocal,  // fastest for the GPU; the host reaches it only through upload()/readback() (staging copy)
  HostVisible,  // HOST_VISIBLE | HOST_COHERENT, persistently mapped: mapped() is valid, no flushes needed
};

struct BufferDesc {
  VkDeviceSize size = 0;  // bytes, > 0; any size (no multiple-of-4 rule)
  VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  MemoryKind memory = MemoryKind::DeviceLocal;
  bool device_address = false;  // adds SHADER_DEVICE_ADDRESS usage; needs features().buffer_device_address
  const char* debug_name = nullptr;
};

class Buffer {
 public:
  static Result<Buffer> create(const Context& ctx, const BufferDesc& desc);
  // A buffer over `size` bytes of the caller's memory at `host` (VK_EXT_external_memory_host,
  // features().external_memory_host): the GPU reads and writes that memory in place, with no copy.
  // `host` and `size` must be multiples of limits().min_imported_host_pointer_alignment, and the memory
  // must stay allocated until the buffer is destroyed (the buffer never frees it). Uses desc.usage,
  // desc.device_address and desc.debug_name; the buffer is HostVisible with mapped() == host.
  static Result<Buffer> import_host(const Context& ctx, void* host, VkDeviceSize size, const BufferDesc& desc);
  // Adopts (Owned) or uses (Borrowed) existing handles. `memory` may be VK_NULL_HANDLE for a borrowed
  // buffer; `mapped` is the host pointer of a host-visible buffer (nullptr otherwise).
  static Buffer wrap(VkDevice device, VkBuffer buffer, VkDeviceMemory memory, VkDeviceSize size,
                     VkBufferUsageFlags usage, MemoryKind kind, void* mapped = nullptr,
                     VkDeviceAddress address = 0, Ownership ownership = Ownership::Borrowed);

  // Move-only (device_object.h).

  struct Released {
    VkBuffer buffer;
    VkDeviceMemory memory;
  };
  // Gives up the handles without destroying them (the caller destroys them); leaves this empty.
  Released release();

  explicit operator bool() const { return s_->buffer != VK_NULL_HANDLE; }
  VkBuffer handle() const { return s_->buffer; }
  VkDeviceMemory memory() const { return s_->memory; }
  VkDeviceSize size() const { return s_->size; }
  VkBufferUsageFlags usage() const { return s_->usage; }
  MemoryKind memory_kind() const { return s_->kind; }
  bool host_visible() const { return s_->mapped != nullptr; }
  bool owned() const { return s_->ownership == Ownership::Owned; }
  void* mapped() const { return s_->mapped; }          // nullptr unless MemoryKind::HostVisible
  VkDeviceAddress device_address() const { return s_->address; }  // 0 unless requested
  // A process-unique number for this buffer (0 when empty). Drivers reuse VkBuffer handle values once a
  // buffer is destroyed (lavapipe's handles are pointers), so caches of descriptor sets key on this instead.
  uint64_t serial() const { return s_->serial; }

  // The mapped memory as `T`s (size() / sizeof(T) of them). Precondition: host_visible().
  template <class T>
  std::span<T> mapped_span() const {
    SVX_CHECK(s_->mapped != nullptr, "mapped_span() on a buffer that is not host-visible");
    return {static_cast<T*>(s_->mapped), static_cast<size_t>(s_->size / sizeof(T))};
  }

 private:
  // The last step of create() and import_host(): the device address when asked for, the debug names.
  void finish(const Context& ctx, const BufferDesc& desc);
  // The first step of both: the VkBuffer (usage from desc, `next` chained), this buffer's state around it.
  Status create_handle(VkDevice device, VkDeviceSize size, const BufferDesc& desc, MemoryKind kind,
                       const void* next, const std::string& what);
  struct State {
    DeviceRef device;
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    VkBufferUsageFlags usage = 0;
    MemoryKind kind = MemoryKind::DeviceLocal;
    void* mapped = nullptr;
    VkDeviceAddress address = 0;
    Ownership ownership = Ownership::Owned;
    uint64_t serial = 0;
    void destroy() const;  // the handles that are set, in reverse order of creation
  };
  Unique<State> s_;
};

}  // namespace sonovox::gpu
