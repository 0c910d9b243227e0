//! ROS `camera_info` YAML: a camera model or a typed error.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = vision::CameraModel::from_camera_info_yaml(text, grasp_core::Pose::identity());
    }
});
