/* sonovox.h: the stable C ABI of the sonovox ultrasound engine (libsonovox.so). C99, no other header needed.
 *
 * Conventions
 *  - Opaque handles (svx_context, svx_body, svx_rig, svx_simulator) made by *_create / *_load and freed by
 *    *_destroy (a NULL handle is accepted by *_destroy and does nothing). Destroy every handle made from a
 *    context before the context, and a simulator before its body and rig: a *_destroy that would break that
 *    order returns SVX_ERROR_INVALID_ARGUMENT naming what is still live and destroys nothing.
 *  - Every call returns an svx_status. On failure, svx_last_error(ctx) holds a message naming what was
 *    expected, what was found and where; calls that cannot name a context (a NULL handle, svx_context_create,
 *    svx_probe_preset) leave it in svx_last_error(NULL), the calling thread's own slot. Errors are recorded
 *    in both slots. No C++ exception, exit() or abort() leaves the library.
 *  - Every descriptor struct starts with `uint32_t struct_size` = sizeof(the struct) as the host compiled it.
 *    Fields are only ever appended: the library reads the fields that lie inside struct_size and takes
 *    defaults for the rest, so an older host keeps working with a newer library. A struct_size smaller
 *    than the struct's first published size is SVX_ERROR_INVALID_ARGUMENT. Fill descriptors with their
 *    *_init / svx_probe_preset function first, then change what you need.
 *  - Units in names: mm, deg, MHz, dB. World frame: body mm, +x anterior, +y toward the body's left, +z up.
 *  - Vulkan handles travel as void* (dispatchable: VkInstance, VkPhysicalDevice, VkDevice, VkQueue) and
 *    uint64_t (non-dispatchable: VkImage, VkSemaphore, cast with (uint64_t)(uintptr_t) on 64-bit hosts);
 *    layouts and pipeline stages are the Vulkan enum values as int32_t / uint32_t.
 *
 * Thread rules
 *  - svx_version, svx_version_string, svx_status_string, svx_probe_preset, svx_placement_init,
 *    svx_*_init and svx_last_error(NULL) may be called from any thread at any time.
 *  - A context and every handle made from it are externally synchronised: one thread at a time may call
 *    functions on that context or its handles (use a mutex or one worker thread). Different contexts may
 *    be used from different threads at once.
 *  - With a borrowed device (svx_context_desc.vulkan), sonovox submits to the host's queue inside
 *    svx_simulator_create, svx_simulator_scan*, svx_body_export_mesh (GPU methods) and *_destroy; the host
 *    must not use that VkQueue from another thread during those calls (Vulkan requires queue access to
 *    be externally synchronised).
 *  - The pointer returned by svx_last_error(ctx) stays valid until the next call on that context.
 */
#ifndef SONOVOX_SONOVOX_H
#define SONOVOX_SONOVOX_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#  if defined(SONOVOX_CAPI_BUILD)
#    define SVX_API __declspec(dllexport)
#  else
#    define SVX_API __declspec(dllimport)
#  endif
#elif defined(__GNUC__) || defined(__clang__)
#  define SVX_API __attribute__((visibility("default")))
#else
#  define SVX_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---- version ------------------------------------------------------------------------------------ */
#define SVX_MAKE_VERSION(major, minor, patch) (((uint32_t)(major) << 22) | ((uint32_t)(minor) << 12) | (uint32_t)(patch))
#define SVX_VERSION_MAJOR(v) ((uint32_t)(v) >> 22)
#define SVX_VERSION_MINOR(v) (((uint32_t)(v) >> 12) & 0x3FFu)
#define SVX_VERSION_PATCH(v) ((uint32_t)(v) & 0xFFFu)
/* The ABI this header describes. A library with the same major version and a minor >= this one has every
 * function and field declared here. */
#define SVX_HEADER_VERSION SVX_MAKE_VERSION(0, 2, 0)

SVX_API uint32_t svx_version(void);            /* the library's version, SVX_MAKE_VERSION packing */
SVX_API const char* svx_version_string(void);  /* "0.2.0" */

/* ---- status ------------------------------------------------------------------------------------- */
typedef enum svx_status {
  SVX_OK = 0,
  SVX_ERROR_INVALID_ARGUMENT = 1, /* NULL where a value is needed, out of range, NaN, struct_size too small */
  SVX_ERROR_NOT_FOUND = 2,        /* a file, device, joint or skin surface that should exist does not */
  SVX_ERROR_IO = 3,               /* the OS refused a read or write */
  SVX_ERROR_UNSUPPORTED = 4,      /* the device, file or this build of the library cannot do it */
  SVX_ERROR_OUT_OF_MEMORY = 5,    /* host or device allocation failed or would exceed a limit */
  SVX_ERROR_DEVICE_LOST = 6,      /* the GPU went away; destroy the context */
  SVX_ERROR_BUFFER_TOO_SMALL = 7, /* a caller buffer is smaller than the result; the message says the size */
  SVX_ERROR_INTERNAL = 8,         /* a bug in sonovox: please report the message */
  SVX_ERROR_TIMEOUT = 9,          /* GPU work outlasted the context's submit timeout (env SONOVOX_GPU_TIMEOUT,
                                     seconds); the work was waited for, the context stays usable */
  SVX_STATUS_MAX_ENUM = 0x7FFFFFFF
} svx_status;

SVX_API const char* svx_status_string(svx_status status); /* "SVX_OK", ...; "unknown status" otherwise */

/* ---- handles -------------------------------------------------------------------------------------- */
typedef struct svx_context svx_context;
typedef struct svx_body svx_body;
typedef struct svx_rig svx_rig;
typedef struct svx_simulator svx_simulator;

/* Last error text (UTF-8, never NULL, "" when none). ctx NULL: this thread's last error. */
SVX_API const char* svx_last_error(const svx_context* ctx);

/* ---- context ---------------------------------------------------------------------------------------- */
/* Optional device features a borrowed device has enabled (Vulkan cannot tell us). */
#define SVX_FEATURE_BUFFER_DEVICE_ADDRESS 0x1u
#define SVX_FEATURE_SHADER_INT16 0x2u
#define SVX_FEATURE_SHADER_INT64 0x4u
#define SVX_FEATURE_STORAGE_BUFFER_16BIT 0x8u

/* A host's Vulkan device (Unity: IUnityGraphicsVulkan::Instance(); Godot: RenderingDevice driver
 * resources). Vulkan >= 1.2; queue_family must support compute (and transfer, which compute implies).
 * sonovox never destroys these handles; destroy the svx_context before them. They must come from the
 * system Vulkan loader (libvulkan.so.1). */
typedef struct svx_vulkan_device {
  uint32_t struct_size;
  uint32_t queue_family;
  void* instance;        /* VkInstance */
  void* physical_device; /* VkPhysicalDevice */
  void* device;          /* VkDevice */
  void* queue;           /* VkQueue of queue_family */
  uint32_t features;     /* SVX_FEATURE_* bits the host enabled on `device` */
  uint32_t debug_utils;  /* 1: the host enabled VK_EXT_debug_utils on `instance` */
} svx_vulkan_device;

#define SVX_CONTEXT_VALIDATION 0x1u     /* VK_LAYER_KHRONOS_validation on (own device) / count messages */
#define SVX_CONTEXT_VALIDATION_ENV 0x2u /* validation when env SONOVOX_VALIDATION=1 (the default flags) */

typedef struct svx_context_desc {
  uint32_t struct_size;
  uint32_t flags;               /* SVX_CONTEXT_* */
  const char* app_name;         /* NULL: "sonovox" */
  const char* device_filter;    /* own device: case-insensitive name substring; NULL: env SONOVOX_GPU, best */
  const svx_vulkan_device* vulkan; /* NULL: sonovox creates its own headless instance and device */
} svx_context_desc;

SVX_API svx_status svx_context_desc_init(svx_context_desc* desc);   /* sets struct_size and defaults */
SVX_API svx_status svx_vulkan_device_init(svx_vulkan_device* dev);
SVX_API svx_status svx_context_create(const svx_context_desc* desc, svx_context** out_ctx);
SVX_API svx_status svx_context_destroy(svx_context* ctx);

typedef struct svx_context_info {
  uint32_t struct_size;
  uint32_t borrowed;              /* 1 when the device is the host's */
  uint32_t validation;            /* 1 when validation messages are counted */
  uint32_t queue_family;
  uint64_t validation_messages;   /* validation warnings + errors seen so far */
  char device_name[256];
} svx_context_info;
SVX_API svx_status svx_context_get_info(svx_context* ctx, svx_context_info* out);

/* ---- body ----------------------------------------------------------------------------------------- */
/* spec: "phantom" or "phantom:VOXEL_MM" (the built-in phantom, 2 mm by default), a folder of PNG label
 * slices (AustinMan layout) or a .vdb file written by sonovox. */
SVX_API svx_status svx_body_load(svx_context* ctx, const char* spec, svx_body** out_body);
SVX_API svx_status svx_body_destroy(svx_body* body);

typedef struct svx_body_info {
  uint32_t struct_size;
  uint32_t reserved;
  double voxel_mm;
  double origin_mm[3];   /* world position of voxel (0,0,0)'s centre */
  double bbox_mm[6];     /* outer faces of the active voxels: xmin, ymin, zmin, xmax, ymax, zmax */
  uint64_t active_voxels;
} svx_body_info;
SVX_API svx_status svx_body_get_info(svx_body* body, svx_body_info* out);
/* The tissue label (AustinMan gray value, 0 = air) at a rest-pose world point (nearest voxel). */
SVX_API svx_status svx_body_label_at(svx_body* body, const double point_mm[3], uint8_t* out_label);

typedef enum svx_mesh_method {
  SVX_MESH_GREEDY = 0,   /* voxel faces merged into rectangles */
  SVX_MESH_CUBES = 1,    /* every voxel face */
  SVX_MESH_MARCHING_CUBES = 2,     /* welded, watertight, on the GPU */
  SVX_MESH_MARCHING_CUBES_CPU = 3, /* the same triangles on the CPU */
  SVX_MESH_METHOD_MAX_ENUM = 0x7FFFFFFF
} svx_mesh_method;

typedef struct svx_mesh_desc {
  uint32_t struct_size;
  svx_mesh_method method;
  uint32_t skin_only;        /* 1: the skin surface only (default); 0: tissue layers (`labels`) */
  uint32_t label_count;      /* 0 with skin_only = 0: every label present */
  const uint8_t* labels;     /* label_count gray values */
} svx_mesh_desc;

typedef struct svx_mesh_stats {
  uint32_t struct_size;
  uint32_t layers;
  uint64_t triangles;
  uint64_t vertices;
} svx_mesh_stats;

SVX_API svx_status svx_mesh_desc_init(svx_mesh_desc* desc);
/* Meshes the rest-pose body and writes .glb or .ply (by extension) atomically. stats may be NULL. */
SVX_API svx_status svx_body_export_mesh(svx_body* body, const svx_mesh_desc* desc, const char* path,
                                        svx_mesh_stats* stats);

/* ---- rig, pose, breathing ------------------------------------------------------------------------------ */
/* A glTF 2.0 rig (.gltf or .glb) fitted to a body (assets/rigs/). */
SVX_API svx_status svx_rig_load(svx_context* ctx, const char* path, svx_rig** out_rig);
SVX_API svx_status svx_rig_destroy(svx_rig* rig);
SVX_API svx_status svx_rig_joint_count(svx_rig* rig, uint32_t* out_count);
/* Name of joint `index` into a caller buffer (NUL-terminated); BUFFER_TOO_SMALL names the size needed. */
SVX_API svx_status svx_rig_joint_name(svx_rig* rig, uint32_t index, char* buffer, size_t buffer_size);

typedef enum svx_breath_model {
  SVX_BREATH_ORGAN_MOTION = 0, /* chest wall out, diaphragm, liver, kidneys, spleen move caudally */
  SVX_BREATH_BONE_SCALE = 1,   /* chest bone scale */
  SVX_BREATH_NONE = 2,
  SVX_BREATH_MODEL_MAX_ENUM = 0x7FFFFFFF
} svx_breath_model;

/* How posed-space sample points find their rest-pose tissue (engine/rig/mapping). IDENTITY: rest pose. */
typedef enum svx_mapping_mode {
  SVX_MAPPING_IDENTITY = 0,
  SVX_MAPPING_SPHERE = 1,
  SVX_MAPPING_HULL = 2,
  SVX_MAPPING_INVERSE = 3,
  SVX_MAPPING_MODE_MAX_ENUM = 0x7FFFFFFF
} svx_mapping_mode;

/* ---- probe ------------------------------------------------------------------------------------------ */
typedef enum svx_probe_type {
  SVX_PROBE_CONVEX = 0, /* abdominal: 3.5 MHz, 50 mm radius, 60 deg, 160 mm */
  SVX_PROBE_LINEAR = 1, /* small parts: 7.5 MHz, 38 mm wide, 50 mm */
  SVX_PROBE_PHASED = 2, /* cardiac: 2.5 MHz, 90 deg, 160 mm */
  SVX_PROBE_TYPE_MAX_ENUM = 0x7FFFFFFF
} svx_probe_type;

typedef struct svx_probe_desc {
  uint32_t struct_size;
  svx_probe_type type;
  double radius_mm;          /* convex face radius */
  double field_of_view_deg;  /* convex, phased */
  double width_mm;           /* linear */
  double aperture_mm;        /* active aperture (lateral beam width) */
  double depth_mm;
  double frequency_mhz;
  double gain_db;
  double tgc_db[8];          /* per depth band, band b centred at (b + 0.5) * depth_mm / 8 */
  double dynamic_range_db;
  double focal_depth_mm;
  double slice_thickness_mm; /* elevational */
  uint32_t lines;            /* scan lines, 1..1024 */
  uint32_t samples;          /* display samples per line, 1..4096; lines * samples <= 2^20 */
  uint32_t elevation_samples;/* 1..7 */
  uint32_t seed;             /* scatterer field seed: same seed, same speckle */
  uint32_t image_width;      /* output image, pixels, 1..4096 */
  uint32_t image_height;
  double bandwidth;          /* since 0.2: pulse-echo -6 dB fractional bandwidth (0.6 = 60 %): the pulse length */
} svx_probe_desc;

/* Fills *desc with the preset of `type` (desc->struct_size must be set by the caller). */
SVX_API svx_status svx_probe_preset(svx_probe_type type, svx_probe_desc* desc);

#define SVX_PLACEMENT_SNAP_TO_SKIN 0x1u /* slide the probe along its beam axis onto the skin first */

/* Where the probe is: face centre and orientation in posed-space mm. */
typedef struct svx_placement {
  uint32_t struct_size;
  uint32_t flags;          /* SVX_PLACEMENT_* */
  double position_mm[3];
  double beam[3];          /* into the body; need not be unit */
  double lateral[3];       /* image +x; made orthogonal to beam */
} svx_placement;
SVX_API svx_status svx_placement_init(svx_placement* placement); /* at the origin, beam -z, lateral +x */

/* ---- simulator -------------------------------------------------------------------------------------- */
typedef struct svx_simulator_desc {
  uint32_t struct_size;
  svx_mapping_mode mapping; /* used once a rig is posed; IDENTITY without a rig */
  svx_body* body;           /* required; must outlive the simulator */
  svx_rig* rig;             /* optional (NULL: the body stays in its rest pose); must outlive the simulator */
} svx_simulator_desc;
SVX_API svx_status svx_simulator_desc_init(svx_simulator_desc* desc);
SVX_API svx_status svx_simulator_create(svx_context* ctx, const svx_simulator_desc* desc, svx_simulator** out_sim);
SVX_API svx_status svx_simulator_destroy(svx_simulator* sim);

/* Pose: JSON text (assets/poses format) or a file; NULL text/path: the rest pose. Needs a rig. */
SVX_API svx_status svx_simulator_set_pose_json(svx_simulator* sim, const char* json);
SVX_API svx_status svx_simulator_set_pose_file(svx_simulator* sim, const char* path);
/* Breathing phase (finite; wraps to 0..1; inhalation 0.5 - 0.5 cos(2 pi phase)). Needs a rig. */
SVX_API svx_status svx_simulator_set_breath(svx_simulator* sim, double phase, svx_breath_model model);
SVX_API svx_status svx_simulator_set_mapping(svx_simulator* sim, svx_mapping_mode mode);

/* Slides the placement along its beam onto the skin (search within search_mm; <= 0: 1000 mm). */
SVX_API svx_status svx_simulator_snap_to_skin(svx_simulator* sim, const svx_placement* in, double search_mm,
                                              svx_placement* out);

/* What a scan produced besides pixels (filled when non-NULL). */
typedef struct svx_frame_info {
  uint32_t struct_size;
  uint32_t width, height;    /* image pixels */
  uint32_t lines, samples;   /* envelope shape */
  uint32_t reserved;
  double position_mm[3];     /* the probe frame used (after snapping), orthonormal */
  double beam[3];
  double lateral[3];
  double elevation[3];
  double mm_per_px;          /* fan in image pixels (sonovox scan --json "fan") */
  double apex_px[2], radius_px[2], angle_deg[2]; /* convex, phased */
  double x_px[2], y_px[2];                       /* linear */
  double gpu_ms_total;
} svx_frame_info;

/* Caller CPU buffers; any pointer may be NULL (not wanted). Sizes are in elements. Row-major, row 0 at the
 * top: image and labels/mask image_width * image_height bytes; envelope lines * samples floats (before log
 * compression); BUFFER_TOO_SMALL when a given buffer is smaller. */
typedef struct svx_scan_output {
  uint32_t struct_size;
  uint32_t reserved;
  uint8_t* image;   size_t image_size;    /* B-mode, 8-bit gray, 0 outside the fan */
  uint8_t* labels;  size_t labels_size;   /* tissue gray value shown at each pixel, 0 outside the fan */
  uint8_t* mask;    size_t mask_size;     /* 255 inside the fan */
  float* envelope;  size_t envelope_size;
  svx_frame_info* info;
} svx_scan_output;
SVX_API svx_status svx_scan_output_init(svx_scan_output* out);

SVX_API svx_status svx_simulator_scan(svx_simulator* sim, const svx_probe_desc* probe, const svx_placement* placement,
                                      const svx_scan_output* out);

/* The host's VkImage to render into (2D, one mip, one layer, image_width x image_height of the probe,
 * usage TRANSFER_DST, created on the context's borrowed VkDevice).
 *   R8_UNORM: the B-mode gray.  RGBA8 (R8G8B8A8_UNORM or _SRGB): R = G = B = gray, A = 255.
 * Hand-off: the image is in `old_layout` when the host's earlier work is done (UNDEFINED discards it);
 * sonovox records, on the context's queue, a barrier old_layout -> TRANSFER_DST_OPTIMAL, a buffer-to-image
 * copy and a barrier -> `new_layout` (for all later commands on any stage), after waiting on
 * `wait_semaphore` (if not 0) at `wait_stage_mask` (0: all commands), and signals `signal_semaphore` (if not
 * 0) when the copy completes. Binary semaphores. The call returns once the copy is submitted: later
 * submissions to the same queue see the image in new_layout; use signal_semaphore for other queues. The
 * next scan into an image, and svx_simulator_destroy, first wait for this copy. */
typedef enum svx_image_format {
  SVX_IMAGE_R8_UNORM = 0,
  SVX_IMAGE_RGBA8_UNORM = 1,
  SVX_IMAGE_FORMAT_MAX_ENUM = 0x7FFFFFFF
} svx_image_format;

typedef struct svx_vulkan_image_target {
  uint32_t struct_size;
  svx_image_format format;
  uint64_t image;            /* VkImage */
  uint32_t width, height;    /* must equal the probe's image size */
  int32_t old_layout;        /* VkImageLayout */
  int32_t new_layout;        /* VkImageLayout, e.g. SHADER_READ_ONLY_OPTIMAL (5) */
  uint64_t wait_semaphore;   /* VkSemaphore or 0 */
  uint32_t wait_stage_mask;  /* VkPipelineStageFlags */
  uint32_t reserved;
  uint64_t signal_semaphore; /* VkSemaphore or 0 */
} svx_vulkan_image_target;
SVX_API svx_status svx_vulkan_image_target_init(svx_vulkan_image_target* target);

/* Scans and writes the image into target->image; `out` (may be NULL) also receives CPU copies. */
SVX_API svx_status svx_simulator_scan_to_vulkan_image(svx_simulator* sim, const svx_probe_desc* probe,
                                                      const svx_placement* placement,
                                                      const svx_vulkan_image_target* target,
                                                      const svx_scan_output* out);

/* Per-stage timings of the last scan: GPU stages (points, mapping, sample, line, axial, lateral,
 * scan_convert) from timestamp queries, then host stages ("host_scan", the whole scan call's wall time,
 * and "host_image_copy" for scans into a VkImage). Milliseconds. */
SVX_API svx_status svx_simulator_stage_count(svx_simulator* sim, uint32_t* out_count);
SVX_API svx_status svx_simulator_stage(svx_simulator* sim, uint32_t index, const char** out_name, double* out_ms);

/* ---- slices ----------------------------------------------------------------------------------------- */
typedef struct svx_slice_desc {
  uint32_t struct_size;
  uint32_t width_px, height_px;
  uint32_t reserved;
  double origin_mm[3];   /* image centre */
  double normal[3];      /* plane normal, need not be unit */
  double up[3];          /* toward the image top; projected into the plane */
  double pixel_mm;
} svx_slice_desc;
SVX_API svx_status svx_slice_desc_init(svx_slice_desc* desc); /* 256 x 256, 1 mm, coronal through 0,0,0 */
/* Nearest tissue label per pixel centre, row-major, row 0 at the top; labels_size >= width * height. */
SVX_API svx_status svx_simulator_slice(svx_simulator* sim, const svx_slice_desc* desc, uint8_t* labels,
                                       size_t labels_size);

#ifdef __cplusplus
}
#endif

#endif /* SONOVOX_SONOVOX_H */
