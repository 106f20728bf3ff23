// Opens a block of GLSL/C++ shared declarations (no include guard: every *_shared.h includes it once at
// its start and shared_end.h at its end). In C++ the block is namespace sonovox::gpu::shader with GLSL's
// scalar and vector names; SVX_CONST declares a constant both languages read.
#ifdef __cplusplus
#include <cstdint>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>
namespace sonovox::gpu::shader {
using uint = uint32_t;
using uvec4 = glm::uvec4;
using ivec4 = glm::ivec4;
using vec4 = glm::vec4;
using mat4 = glm::mat4;
#define SVX_CONST(type, name, value) inline constexpr type name = value
#else
#define SVX_CONST(type, name, value) const type name = value
#endif
