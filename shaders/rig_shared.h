// The rig stage's GPU structs and constants (weights, skinning, breathing, the posed -> rest mapping),
// shared between its shaders (GLSL) and engine/rig (sonovox/rig/rig_layout.h static_asserts their std430
// layout). Apart from shaders/sonovox_shared.h so a change here rebuilds only this stage.
#ifndef SONOVOX_RIG_SHARED_H
#define SONOVOX_RIG_SHARED_H

#include "sonovox_shared.h"  // DispatchBase, kSpecLocalSizeX

#include "shared_begin.h"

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

#include "shared_end.h"
#endif
