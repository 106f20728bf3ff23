// VK_LAYER_KHRONOS_validation + VK_EXT_debug_utils: every WARNING or ERROR is counted and kept.
#include <cstring>
#include <string>
#include <vector>

#include "context_impl.h"
#include "vk_util.h"

namespace sonovox::gpu {

void ValidationLog::add(std::string text) {
  std::lock_guard lock(mutex_);
  ++count_;
  if (messages_.size() < kMaxStored) messages_.push_back(std::move(text));
}

void ValidationLog::add_loader(std::string text) {
  std::lock_guard lock(mutex_);
  if (loader_.size() < kMaxStored) loader_.push_back(std::move(text));
}

std::vector<std::string> ValidationLog::loader_messages() const {
  std::lock_guard lock(mutex_);
  return loader_;
}

size_t ValidationLog::count() const {
  std::lock_guard lock(mutex_);
  return count_;
}

std::vector<std::string> ValidationLog::messages() const {
  std::lock_guard lock(mutex_);
  return messages_;
}

void ValidationLog::clear() {
  std::lock_guard lock(mutex_);
  count_ = 0;
  messages_.clear();
}

namespace validation_internal {
namespace {

VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                          VkDebugUtilsMessageTypeFlagsEXT types,
                                          const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* log = static_cast<ValidationLog*>(user);
  std::string text = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "[error]" : "[warning]";
  if (types & VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT) text += "[validation]";
  if (types & VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT) text += "[performance]";
  if (types & VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT) text += "[general]";
  if (data != nullptr) {
    if (data->pMessageIdName != nullptr) text += std::string(" ") + data->pMessageIdName;
    if (data->pMessage != nullptr) text += std::string(": ") + data->pMessage;
  }
  const bool from_loader = data != nullptr && data->pMessageIdName != nullptr &&
                           std::strcmp(data->pMessageIdName, "Loader Message") == 0 &&
                           (types & VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT) == 0;
  if (from_loader) {
    log->add_loader(std::move(text));
  } else {
    log->add(std::move(text));
  }
  return VK_FALSE;  // never make the call fail: the test decides what a message means
}

}  // namespace

VkDebugUtilsMessengerCreateInfoEXT messenger_info(ValidationLog* log) {
  VkDebugUtilsMessengerCreateInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  info.pfnUserCallback = on_message;
  info.pUserData = log;
  return info;
}

Status check_layer_available() {
  uint32_t count = 0;
  SVX_VK_TRY(vkEnumerateInstanceLayerProperties(&count, nullptr), "vkEnumerateInstanceLayerProperties");
  std::vector<VkLayerProperties> layers(count);
  SVX_VK_TRY(vkEnumerateInstanceLayerProperties(&count, layers.data()), "vkEnumerateInstanceLayerProperties");
  layers.resize(count);
  bool found = false;
  std::string names;
  for (const VkLayerProperties& l : layers) {
    if (std::strcmp(l.layerName, kLayer) == 0) found = true;
    names += std::string(names.empty() ? "" : ", ") + l.layerName;
  }
  if (!found) {
    return fail(ErrorCode::NotFound, "Vulkan validation was requested (ContextDesc::validation or "
                "SONOVOX_VALIDATION=1) but ", kLayer, " is not installed (Debian: apt install "
                "vulkan-validationlayers; or set VK_LAYER_PATH to its json folder); layers found: ",
                names.empty() ? "none" : names);
  }
  // VK_EXT_debug_utils comes from the loader or from the layer itself.
  for (const char* layer : {static_cast<const char*>(nullptr), kLayer}) {
    uint32_t n = 0;
    if (vkEnumerateInstanceExtensionProperties(layer, &n, nullptr) != VK_SUCCESS) continue;
    std::vector<VkExtensionProperties> exts(n);
    if (vkEnumerateInstanceExtensionProperties(layer, &n, exts.data()) != VK_SUCCESS) continue;
    for (uint32_t i = 0; i < n; ++i) {
      if (std::strcmp(exts[i].extensionName, VK_EXT_DEBUG_UTILS_EXTENSION_NAME) == 0) return ok_status();
    }
  }
  return fail(ErrorCode::Unsupported, "Vulkan validation was requested but ", VK_EXT_DEBUG_UTILS_EXTENSION_NAME,
              " is not available, so its messages cannot be collected");
}

}  // namespace validation_internal

size_t Context::validation_message_count() const { return impl().log.count(); }
std::vector<std::string> Context::validation_messages() const { return impl().log.messages(); }
std::vector<std::string> Context::loader_messages() const { return impl().log.loader_messages(); }
void Context::clear_validation_messages() { impl_->log.clear(); }

std::string Context::validation_report() const {
  const std::vector<std::string> messages = validation_messages();
  std::string out = std::to_string(validation_message_count()) + " validation message(s)";
  for (const std::string& m : messages) out += "\n" + m;
  if (validation_message_count() > messages.size()) out += "\n(more not kept)";
  const std::vector<std::string> loader = loader_messages();
  if (!loader.empty()) out += "\n" + std::to_string(loader.size()) + " loader message(s), not counted:";
  for (const std::string& m : loader) out += "\n" + m;
  return out;
}

void Context::set_debug_name(VkObjectType type, uint64_t handle, const char* name) const {
  const Impl& im = impl();
  if (im.set_object_name == nullptr || name == nullptr || handle == 0) return;
  VkDebugUtilsObjectNameInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
  info.objectType = type;
  info.objectHandle = handle;
  info.pObjectName = name;
  im.set_object_name(im.device, &info);  // a naming failure is not worth failing for
}

}  // namespace sonovox::gpu
