// shared/pose.wgsl — indices of the pose vector. GENERATED from
// body::POSE_TABLE by gpu::shaders::pose_constants_wgsl(); a test fails
// when this file and the table disagree. Do not edit by hand.

const POSE_DIM: u32 = 28u;
const P_ROOT_TX: u32 = 0u;
const P_ROOT_TY: u32 = 1u;
const P_ROOT_TZ: u32 = 2u;
const P_ROOT_YAW: u32 = 3u;
const P_ROOT_PITCH: u32 = 4u;
const P_ROOT_ROLL: u32 = 5u;
const P_TORSO_SWING_X: u32 = 6u;
const P_TORSO_SWING_Z: u32 = 7u;
const P_TORSO_TWIST: u32 = 8u;
const P_NECK_SWING_X: u32 = 9u;
const P_NECK_SWING_Z: u32 = 10u;
const P_NECK_TWIST: u32 = 11u;
const P_L_SHOULDER_SWING_X: u32 = 12u;
const P_L_SHOULDER_SWING_Z: u32 = 13u;
const P_L_SHOULDER_TWIST: u32 = 14u;
const P_L_ELBOW_FLEX: u32 = 15u;
const P_R_SHOULDER_SWING_X: u32 = 16u;
const P_R_SHOULDER_SWING_Z: u32 = 17u;
const P_R_SHOULDER_TWIST: u32 = 18u;
const P_R_ELBOW_FLEX: u32 = 19u;
const P_L_HIP_SWING_X: u32 = 20u;
const P_L_HIP_SWING_Z: u32 = 21u;
const P_L_HIP_TWIST: u32 = 22u;
const P_L_KNEE_FLEX: u32 = 23u;
const P_R_HIP_SWING_X: u32 = 24u;
const P_R_HIP_SWING_Z: u32 = 25u;
const P_R_HIP_TWIST: u32 = 26u;
const P_R_KNEE_FLEX: u32 = 27u;
