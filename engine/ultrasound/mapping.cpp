// TranslationMapping: a rigidly moved body as a real GPU mapping pass (us_map_translate.comp).
#include <cstdint>

#include "sonovox/ultrasound/scanner.h"
#include "sonovox/shaders/us_map_translate_comp.h"
#include "us_layout.h"

namespace sonovox {

struct TranslationMapping::Impl {
  gpu::ComputePipeline pipe;
  gpu::DescriptorPool pool;
  uint64_t bound = 0;  // serial of the points buffer the set refers to (0: none)
  VkDescriptorSet set = VK_NULL_HANDLE;
};

TranslationMapping::TranslationMapping() : impl_(std::make_unique<Impl>()) {}
TranslationMapping::~TranslationMapping() = default;

Result<std::unique_ptr<TranslationMapping>> TranslationMapping::create(gpu::Context& ctx) {
  std::unique_ptr<TranslationMapping> m(new TranslationMapping());
  auto pipe = gpu::ComputePipeline::create(ctx, {.spirv = kUsMapTranslateCompSpv,
                                                 .storage_buffer_count = 1,
                                                 .push_constant_size = sizeof(gpu::shader::UsTranslatePush),
                                                 .specialization = {gpu::shader::kUsLocalSize},
                                                 .debug_name = "us_map_translate"});
  if (!pipe) return pipe.error();
  m->impl_->pipe = std::move(*pipe);
  auto pool = gpu::DescriptorPool::create(ctx, {.max_sets = 1, .max_storage_buffers = 1});
  if (!pool) return pool.error();
  m->impl_->pool = std::move(*pool);
  return m;
}

Status TranslationMapping::record(gpu::Context& ctx, VkCommandBuffer cmd, const gpu::Buffer& points, uint32_t count) {
  Impl& m = *impl_;
  if (m.bound != points.serial()) {
    if (Status st = m.pool.reset(); !st) return st;
    auto set = m.pool.allocate_storage_set(ctx, m.pipe, {{0, &points}});
    if (!set) return set.error();
    m.set = *set;
    m.bound = points.serial();
  }
  m.pipe.bind(cmd);
  m.pipe.bind_set(cmd, m.set);
  gpu::shader::UsTranslatePush push{};
  push.offset_mm = glm::vec4(glm::vec3(offset_mm), 0.0f);
  m.pipe.push(cmd, push);  // dispatch_1d overwrites the DispatchBase at offset 0
  auto n = gpu::dispatch_1d(ctx, cmd, m.pipe, count, gpu::shader::kUsLocalSize);
  if (!n) return n.error();
  return ok_status();
}

}  // namespace sonovox
