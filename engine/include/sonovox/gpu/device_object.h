#pragma once
// The move-only ownership every engine/gpu wrapper shares, written once.
//
// Unique<State> owns the Vulkan handles of a plain struct `State` that has
//   DeviceRef device;  Ownership ownership = Ownership::Owned;  void destroy() const;  // non-null handles
// Moving leaves State{} behind; destruction, reset() and reassignment first wait out timed-out work
// (DeviceRef::settle) and then call State::destroy() when the state is Owned; release() gives the handles
// up. A wrapper holding one is move-only with no special members of its own (the rule of zero).
//
// DeviceObject<Handle, Destroy> is the one-handle case (render passes, samplers, pools, fences, ...).
#include <utility>

#include <vulkan/vulkan.h>

#include "sonovox/gpu/device_ref.h"
#include "sonovox/gpu/ownership.h"

namespace sonovox::gpu {

template <class State>
class Unique {
 public:
  Unique() = default;
  explicit Unique(State state) : s_(std::move(state)) {}
  Unique(Unique&& other) noexcept : s_(std::exchange(other.s_, State{})) {}
  Unique& operator=(Unique&& other) noexcept {
    if (this != &other) {
      reset();
      s_ = std::exchange(other.s_, State{});
    }
    return *this;
  }
  Unique(const Unique&) = delete;
  Unique& operator=(const Unique&) = delete;
  ~Unique() { reset(); }

  // Destroys the handles (when Owned) and leaves State{}.
  void reset() {
    if (s_.ownership == Ownership::Owned && s_.device != VK_NULL_HANDLE) {
      s_.device.settle();
      s_.destroy();
    }
    s_ = State{};
  }
  // The state as it was, handles not destroyed (the caller destroys them); leaves State{}.
  State release() { return std::exchange(s_, State{}); }

  State* operator->() { return &s_; }
  const State* operator->() const { return &s_; }
  State& operator*() { return s_; }
  const State& operator*() const { return s_; }

 private:
  State s_;
};

template <class Handle, auto Destroy>
struct HandleState {
  DeviceRef device;
  Handle handle = VK_NULL_HANDLE;
  Ownership ownership = Ownership::Owned;
  void destroy() const {
    if (handle != VK_NULL_HANDLE) Destroy(device, handle, nullptr);
  }
};

// A VkDevice-owned handle with its destroy function.
template <class Handle, auto Destroy>
class DeviceObject {
 public:
  static DeviceObject wrap(VkDevice device, Handle handle, Ownership ownership = Ownership::Borrowed) {
    DeviceObject o;
    o.s_ = Unique<State>(State{device, handle, ownership});
    return o;
  }

  Handle release() { return s_.release().handle; }
  explicit operator bool() const { return s_->handle != VK_NULL_HANDLE; }
  Handle handle() const { return s_->handle; }
  VkDevice device() const { return s_->device; }
  const DeviceRef& device_ref() const { return s_->device; }
  bool owned() const { return s_->ownership == Ownership::Owned; }

 private:
  using State = HandleState<Handle, Destroy>;
  Unique<State> s_;
};

}  // namespace sonovox::gpu
