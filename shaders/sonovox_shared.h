// Shared between GLSL (shaders/*.comp include it) and C++ (engine/include/sonovox/gpu/shared.h includes
// it): structs, binding numbers and constants the shaders read. Only 4-byte scalars and 16-byte vectors,
// so std430 and C++ layouts agree; the C++ side static_asserts the sizes and offsets.
#ifndef SONOVOX_SHARED_H
#define SONOVOX_SHARED_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/vec4.hpp>
#include <glm/mat4x4.hpp>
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

// --- engine/gpu conventions ---------------------------------------------------------------------
// Specialization constant id that carries a compute shader's local_size_x
// (`layout(local_size_x_id = kSpecLocalSizeX) in;`), so C++ picks the size at pipeline creation.
SVX_CONST(uint, kSpecLocalSizeX, 0u);

// dispatch_1d() (engine/gpu/dispatch.h) splits a 1-D launch into several vkCmdDispatch calls when the group
// count would exceed maxComputeWorkGroupCount[0]. Before each one it writes this struct into the push
// constants (at offset 0 unless told otherwise): the element index is `base + gl_GlobalInvocationID.x`,
// and invocations with index >= count return.
struct DispatchBase {
  uint base;   // index of the first element this vkCmdDispatch covers
  uint count;  // total number of elements of the whole launch
  uint pad0;
  uint pad1;
};


// --- NanoVDB label sampling (tests/gpu, ultrasound sampler later) --------------------------------
SVX_CONST(uint, kNanoSampleBindingGrid, 0u);     // NanoVDB buffer (uint words)
SVX_CONST(uint, kNanoSampleBindingPoints, 1u);   // ivec4 index coordinates
SVX_CONST(uint, kNanoSampleBindingOut, 2u);      // uint labels
SVX_CONST(uint, kNanoSampleLocalSize, 64u);


// --- ultrasound: shaders/us_shared.h -------------------------------------------------------------


// nano_sample.comp: labels[i] = label(points[i]), i < dispatch.count.
struct NanoSamplePush {
  DispatchBase dispatch;
};

// nano_sample_bda.comp: the same through the grid's buffer device address (grids of any size).
SVX_CONST(uint, kNanoSampleBdaBindingPoints, 0u);  // ivec4 index coordinates
SVX_CONST(uint, kNanoSampleBdaBindingOut, 1u);     // uint labels
struct NanoSampleBdaPush {
  DispatchBase dispatch;
  uvec4 grid_address;  // .xy = the grid buffer's VkDeviceAddress (low, high); .zw unused
};

// --- tests/gpu: test_fill.comp (out[i] = f(i)) and test_saxpy.comp (out[i] = a[i] * scale + b[i] + bias) --
SVX_CONST(uint, kTestFillBindingOut, 0u);    // uint values
SVX_CONST(uint, kTestSaxpyBindingA, 0u);     // uint inputs
SVX_CONST(uint, kTestSaxpyBindingB, 1u);     // uint inputs
SVX_CONST(uint, kTestSaxpyBindingOut, 2u);   // uint outputs

struct TestFillPush {
  DispatchBase dispatch;
  uint seed;       // f(i) = (i * 2654435761u) ^ seed
  uint pad0;
  uint pad1;
  uint pad2;
};

struct TestSaxpyPush {
  DispatchBase dispatch;
  uint scale;
  uint bias;
  uint pad0;
  uint pad1;
};

// --- mesh: marching cubes on the sparse grid (shaders/mc_*.comp, engine/mesh/mc_gpu.cpp) ---------
// Work comes in "pairs": a cube block (8^3 cubes of the sparse grid's blocks, engine/mesh/mesh_internal.h)
// and one surface through it — the skin (one pair per block) or a tissue label present in the block's
// cube corners. One invocation per pair: its membership (body, or label == L) is loaded into 11 x 11 bit
// rows along z, and a vertex's index is its pair's offset plus the bits set before its slot in the pair's
// row masks. Pairs are ordered label by label, so every layer's vertices and triangles are contiguous.
SVX_CONST(uint, kMcLocalSize, 32u);
SVX_CONST(uint, kMcBindingNeighbors, 0u);    // uint, 27 per block: leaf index or kMcUniformBit | label
SVX_CONST(uint, kMcBindingOwners, 1u);       // uint, 12 per block: 8 block indices of b + (i&1, i>>1&1, i>>2&1), b.xyz, 0
SVX_CONST(uint, kMcBindingLeaves0, 2u);      // labels: uint, 128 per leaf (4 labels a word); skin: 16 per leaf (bits)
SVX_CONST(uint, kMcBindingLeaves1, 3u);      // labels: the leaves from kMcLeavesPerBinding on (skin: unused)
SVX_CONST(uint, kMcBindingTable, 4u);        // uint: 256 triangle counts, then 2 a case: its edge list (below)
SVX_CONST(uint, kMcBindingCounts, 5u);       // uint, 2 per pair: vertices, triangles
SVX_CONST(uint, kMcBindingPairs, 6u);        // uint per pair: block | label << 24 (skin: label 0)
SVX_CONST(uint, kMcBindingOffsets, 7u);      // uint, 2 per pair + 2: exclusive prefix sums (last pair: totals)
SVX_CONST(uint, kMcBindingPrefix, 8u);       // uint, 32 per pair: rows' exclusive vertex counts, 16 bits each
SVX_CONST(uint, kMcBindingRowMasks0, 9u);    // uint, 64 per pair: row x * 8 + y's owned edges, bit axis * 8 + z
SVX_CONST(uint, kMcBindingRowMasks1, 10u);   // the masks of pairs from kMcPairsPerMaskBinding on
SVX_CONST(uint, kMcBindingBlockPairs, 11u);  // labels: uint, n + 1 per block: first entry of the block's pairs
SVX_CONST(uint, kMcBindingPairEntries, 12u); // labels: uint, label << 24 | pair, grouped by block
SVX_CONST(uint, kMcBindingLayerBase, 13u);   // uint, 256: first vertex of each label's layer
SVX_CONST(uint, kMcBindingPositions, 14u);   // float, 3 per vertex: world mm (chunk-bound)
SVX_CONST(uint, kMcBindingNormals, 15u);     // float, 3 per vertex: unit outward normal (chunk-bound)
SVX_CONST(uint, kMcBindingTriangles, 16u);   // uint, 3 per triangle: index in its layer (chunk-bound)
SVX_CONST(uint, kMcBindingLabelSets, 17u);   // labels: uint, 8 per block: bit L = label L in the cube corners
SVX_CONST(uint, kMcBindingTrianglePrefix, 18u);  // uint, 32 per pair: rows' exclusive triangle counts, 16 bits each
SVX_CONST(uint, kMcBindingCount, 19u);       // every mc pipeline's set has bindings 0 .. kMcBindingCount - 1
SVX_CONST(uint, kMcEmitLanes, 8u);           // mc_emit: an invocation per y of a pair (rows x = 0..7)
SVX_CONST(uint, kMcEmitPairsPerGroup, 4u);   // mc_emit: pairs a workgroup
SVX_CONST(uint, kMcPairsPerMaskBinding, 524288u);  // 128 MiB of row masks per binding (lavapipe's range)
SVX_CONST(uint, kMcUniformBit, 0x80000000u);
SVX_CONST(uint, kMcLeavesPerBinding, 262144u);  // 128 MiB of leaves per binding (lavapipe's range limit)
SVX_CONST(uint, kMcTableEdges, 256u);           // start of the edge lists: per case, corner k's edge in bits 4k of
                                                // words (2m, 2m + 1), triangle count in the top 4 bits
SVX_CONST(uint, kMcSpecSkin, 1u);               // specialization constant id: 1 skin, 0 labels
SVX_CONST(uint, kMcSpecMaskSplit, 2u);          // specialization constant id: pair where masks1 starts
SVX_CONST(float, kMcMinCrossing, 0.1f);  // vertices stay this far (in edge lengths) from cube corners

struct McPush {
  DispatchBase dispatch;  // over the pairs (or blocks, for mc_labels) of this launch
  uint first;             // pair (block) index of dispatch element 0
  uint total;             // all pairs (the scan), or blocks
  uint vertex_offset;     // global index of element 0 of the vertex bindings
  uint triangle_offset;   // global index of triangle 0 of the triangle binding
  vec4 origin_voxel;      // world origin (mm) of voxel (0,0,0)'s centre, voxel size (mm)
  uvec4 outputs;          // mc_emit_bda: device addresses of the bound vertex ranges: positions xy, normals zw
  uvec4 triangles;        // mc_emit_bda: xy, the bound triangle range's device address (zw 0)
};
// --- end mesh ----------------------------------------------------------------------------------

// --- render: the 3D view (engine/render, shaders/render_*.vert/.frag) ----------------------------
// Vertices are pulled from a storage buffer (gl_VertexIndex of an indexed draw), so any buffer with
// STORAGE usage holding this layout draws directly: the rig's posed vertex buffer included.
SVX_CONST(uint, kRenderBindingFrame, 0u);     // uniform RenderFrameUbo
SVX_CONST(uint, kRenderBindingVertices, 1u);  // storage RenderVertexGpu[]
SVX_CONST(uint, kRenderBindingTexture, 2u);   // combined image sampler (fan / label image, panels)

struct RenderVertexGpu {
  vec4 position_mm;  // xyz world mm, w = 1
  vec4 normal;       // xyz unit normal, w = 0
};

struct RenderFrameUbo {
  mat4 view_proj;    // world mm -> Vulkan clip space (y down, depth 0..1)
  vec4 eye_mm;       // camera position, w unused
  vec4 light_dir;    // unit vector toward the key light (world), w = ambient
  vec4 fill_dir;     // unit vector toward the fill light, w = its strength
};

struct RenderDrawPush {
  mat4 model;        // object -> world (normals use its upper 3x3: rigid transforms only)
  vec4 color;        // linear RGB, alpha = opacity
  vec4 params;       // x specular strength, y shininess, z 1: textured plane, w alpha cutoff
};
// --- end render -----------------------------------------------------------------------------------

// --- rig: joints and weights (engine/rig/weights.cpp, shaders/rig_weights.glsl, rig_skin.comp) -------
// One RigJointGpu per joint (rig_joint_table() in sonovox/rig/weights.h fills them). The blend geometry
// (head, axis, radii, parent/children) is what svx_rig_weights() reads; the matrices and dual quaternion
// are the pose's (identity in a geometry-only table).
SVX_CONST(uint, kRigNoJoint, 0xFFFFFFFFu);   // no parent / unused child slot
SVX_CONST(uint, kRigMaxChildren, 4u);        // child blend zones per joint (further children do not blend)
SVX_CONST(uint, kRigMaxJoints, 64u);         // = kMaxJoints (skeleton.h)
struct RigJointGpu {
  mat4 skinning;          // rest world -> posed world (mm), posed_world * inverse_bind
  mat4 inverse_skinning;  // posed world -> rest world
  mat4 dq_scale;          // upper 3x3: S = R^T A (A = skinning's 3x3, R its rotation); DQ applies S first
  vec4 dq_real;           // rotation quaternion of skinning (x, y, z, w)
  vec4 dq_dual;           // dual part: 0.5 * (t, 0) * real (x, y, z, w)
  vec4 head_radius;       // xyz: rest head position (mm); w: blend half-width r (mm) of this joint's zone
  vec4 axis;              // xyz: unit bone axis at the head (toward the child); w: 0
  vec4 fade;              // x, y: radial fade start, end (mm from the axis line); z, w: fade along the child bone (t, mm)
  uvec4 children;         // up to kRigMaxChildren child joint indices; kRigNoJoint = unused
  uvec4 info;             // x: parent joint (kRigNoJoint: root); y: child count used; zw: 0
};

// --- rig: GPU skinning (engine/rig/skinning_gpu.cpp, shaders/rig_skin.comp) ---------------------------
SVX_CONST(uint, kRigSkinLocalSize, 128u);
SVX_CONST(uint, kRigSkinBindingJoints, 0u);    // RigJointGpu per joint
SVX_CONST(uint, kRigSkinBindingRest, 1u);      // SkinRestVertexGpu per vertex
SVX_CONST(uint, kRigSkinBindingPosed, 2u);     // SkinVertexGpu per vertex
SVX_CONST(uint, kRigSkinLinearBlend, 0u);
SVX_CONST(uint, kRigSkinDualQuaternion, 1u);
// Rest-pose input, 24 bytes: position, octahedral normal (2 x snorm16: x low), 4 joints (uint8, joint 0 in
// the low byte), 4 weights (unorm8, same order; they sum to 255).
struct SkinRestVertexGpu {
  float px, py, pz;
  uint normal_oct;
  uint joints;
  uint weights;
};
// Posed output, 32 bytes, the same layout as RenderVertexGpu (the renderer pulls it from the storage
// buffer); as a vertex buffer: stride 32, position R32G32B32A32_SFLOAT at 0, normal at 16.
struct SkinVertexGpu {
  vec4 position_mm;  // xyz posed world mm, w = 1
  vec4 normal;       // xyz unit normal, w = 0
};
struct RigSkinPush {
  DispatchBase dispatch;  // over the vertices of this chunk
  uint method;            // kRigSkinLinearBlend or kRigSkinDualQuaternion
  uint joint_count;
  uint breath;            // 1: apply the breathing field (breath below) before the blend
  uint pad0;
  vec4 breath_params[4];  // RigBreathGpu words when the breathing shader include is present
};
// --- end rig ----------------------------------------------------------------------------------------

// --- rig: breathing (engine/rig/deformation.cpp to_gpu(), shaders/rig_breath.glsl) -----------------------
// The rest-space breathing field of one phase (BreathField in sonovox/rig/deformation.h), 64 bytes: the
// words RigSkinPush::breath_params carries. svx_breath_offset() evaluates it exactly like breath_offset().
struct RigBreathGpu {
  vec4 trunk;    // x, y: trunk axis point (mm); z: half depth (x, mm); w: half width (y, mm)
  vec4 heights;  // x: pelvis_z; y: z where the caudal shift reaches full; z: diaphragm_z; w: top_z (mm)
  vec4 amounts;  // x: caudal shift (mm, this phase); y: chest expansion (mm, this phase); z: 1 = enabled; w: 0
  vec4 chest;    // x: z where the chest expansion starts; y: z where it starts to fade; zw: 0
};
// --- end rig: breathing -----------------------------------------------------------------------------

// --- rig: posed -> rest mapping (engine/rig/mapping_gpu.cpp, shaders/rig_map.comp) -------------------
// Bindings: 0 points (vec4, rewritten in place), 1 owners NanoVDB grid (joint + 1), 2 RigJointGpu per joint,
// 3 two vec4 per joint (posed head xyz + reach mm, posed tail xyz), 4 colliders (vec4s), 5 RigMapParams. Push: DispatchBase.
SVX_CONST(uint, kRigMapLocalSize, 64u);
SVX_CONST(uint, kRigMapSphere, 0u);   // specialization constant 1 = the method
SVX_CONST(uint, kRigMapHull, 1u);
SVX_CONST(uint, kRigMapInverse, 2u);
SVX_CONST(float, kRigMapOutside, -1.0e7);  // mm: where points that map outside the body are sent
SVX_CONST(float, kRigMapReachMarginMm, 10.0);  // candidate bones: posed segment within reach + this
SVX_CONST(uint, kRigMapMaxCandidates, 8u);
// A fixed point stops once a step moves q by less than this many field voxels (a quarter of the polish
// target, InverseOptions::converge_voxels = 0.02). The former fixed 1e-4 mm is below float rounding at
// body coordinates (hundreds of mm), so in blend zones the GPU ran every step.
SVX_CONST(float, kRigMapFixedPointStepVoxels, 0.005);
SVX_CONST(float, kRigMapBendDeg, 15.0);  // a joint bent by more than this tries starts outside the body
SVX_CONST(float, kRigMapBendZone, 2.7);  // x blend radius: holds the zone (|t| <= r, rho <= 2.5 r)
// Each invocation maps kRigMapChunk consecutive points (the scanner writes them along a line, so one
// NanoVDB accessor stays hot and the last accepted bone is tried first).
SVX_CONST(uint, kRigMapChunk, 16u);
struct RigMapPush {
  DispatchBase dispatch;  // over chunks
  uint point_count;
  uint pad0;
  uint pad1;
  uint pad2;
};
// rig_map_grid.comp: the points form a lattice points[x + nx * (y + ny * z)] (a slice, or the scanner's
// (elevation, sample, line) fan); the exact inversion runs on every stride-th point per axis (the nodes),
// cells whose corners agree are interpolated, the rest mapped exactly. Bindings 0-5 as above, then
// 6 nodes (vec4: rest xyz, w = owner joint + 1, 0 outside), 7 cells (uint, kRigCell*). Three passes
// (pass: kRigGridPassNodes, kRigGridPassCells, kRigGridPassPoints), each a DispatchBase over its elements
// (nodes, cells, chunks of kRigMapChunk consecutive points).
SVX_CONST(uint, kRigGridPassNodes, 0u);
SVX_CONST(uint, kRigGridPassCells, 1u);
SVX_CONST(uint, kRigGridPassPoints, 2u);
SVX_CONST(uint, kRigCellExact, 0u);   // map each point of the cell exactly
SVX_CONST(uint, kRigCellInside, 1u);  // interpolate the corners' rest points
SVX_CONST(uint, kRigCellAir, 2u);     // every point of the cell is outside the body
struct RigMapGridPush {
  DispatchBase dispatch;
  uvec4 dims;    // xyz: points per axis; w: pass
  uvec4 stride;  // xyz: node stride per axis (>= 1); w: 0
  uvec4 nodes;   // xyz: nodes per axis; w: 0
};
struct RigMapParams {
  vec4 field_origin_voxel;  // owners grid: xyz world position of voxel (0,0,0)'s centre, w voxel size (mm)
  uvec4 counts;             // x joints, y fixed-point iterations, z candidates per sample, w breathing on
  uvec4 counts_colliders;   // x spheres or hulls; y Newton steps (inverse); z polish steps
  vec4 accept;              // x: largest accepted round-trip residual (mm); y: polish target (mm)
  RigBreathGpu breath;
};
// --- end rig: mapping --------------------------------------------------------------------------------

#ifdef __cplusplus
}  // namespace sonovox::gpu::shader
#undef SVX_CONST
#endif
#endif
