#pragma once
// Who destroys a Vulkan handle held by an engine/gpu wrapper.

namespace sonovox::gpu {

// Owned: the wrapper destroys the handle (and frees its memory) when it is destroyed or reassigned.
// Borrowed: the wrapper only uses the handle; whoever gave it keeps the duty to destroy it.
enum class Ownership { Owned, Borrowed };

}  // namespace sonovox::gpu
