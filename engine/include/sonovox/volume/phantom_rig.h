#pragma once
// The built-in phantom's joint centres (mm, the phantom's frame), taken from the same numbers its bones
// are built from (engine/volume/phantom_anatomy.cpp), so a rig made from them (make_phantom_rig() in
// sonovox/rig/skeleton.h) has its joints exactly at the phantom's joints.
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace sonovox {

struct PhantomJoint {
  std::string name;          // humanoid rig joint name (sonovox/rig/skeleton.h), ".L" = +y
  glm::dvec3 position_mm{0};
};

// pelvis, spine_lower (L5/S1), spine_upper (L2/L3), chest (T12/L1), neck (C7/T1), head (atlanto-occipital),
// head_end (vertex of the skull); per side clavicle (sternoclavicular joint), upper_arm (shoulder centre),
// forearm (elbow), hand (wrist), hand_end (finger tips), thigh (femoral head), shin (knee), foot (ankle),
// foot_end (toe tips).
std::vector<PhantomJoint> phantom_joints();

}  // namespace sonovox
