#pragma once
// DeviceRef: the VkDevice every engine/gpu wrapper holds, together with a share in the Context that made
// the device. The Context's device (and instance, messenger, submit objects) is destroyed only when the
// Context *and* every object made on it are gone, so no destruction order can free a device under a live
// buffer, pipeline or pool: hosts may declare their objects in any order.
//
// Before a wrapper destroys its handle it calls settle(): when a submission on the device timed out
// (Context::submit_and_wait or Fence::wait gave up waiting), the GPU may still be executing work that uses
// the handle, so settle() first waits for the queue to drain (or for the device to be lost). Nothing in
// flight is ever freed.
//
// A handle that no Context registered (a host's own device, wrapped by hand) gets a bare reference: it
// converts to the VkDevice and settle() does nothing; its owner keeps the duty to order destruction.
#include <memory>

#include <vulkan/vulkan.h>

namespace sonovox::gpu {

struct DeviceLife;  // engine/gpu/context_impl.h: the Context's shared state

class DeviceRef {
 public:
  DeviceRef() = default;
  // Implicit on purpose: the wrappers store whatever VkDevice they are given. Looks up the live Context
  // that registered `device` (a mutex and a hash lookup; VK_NULL_HANDLE is free).
  DeviceRef(VkDevice device);  // NOLINT(google-explicit-constructor)
  operator VkDevice() const { return device_; }  // NOLINT(google-explicit-constructor)
  VkDevice get() const { return device_; }
  // True when the Context that made the device is kept alive by this reference.
  bool shared() const { return life_ != nullptr; }

  // Waits for the device's queue when a submission timed out and may still run (see above).
  void settle() const;
  // Records that work on the device may still run after a wait gave up (Fence::wait's timeout).
  void mark_pending() const;

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  std::shared_ptr<DeviceLife> life_;
};

}  // namespace sonovox::gpu
