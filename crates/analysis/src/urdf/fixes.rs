//! The data caveats of dragon_quad.json fixed as in the built-in model (roll module inertia,
//! joint limits at the normal form's ±π/2), each with a warning naming the element.

use aerolink_core::multilink::quad::{JOINT_LIMIT_MARGIN, ROLL_INERTIA_FIX};
use aerolink_core::multilink::LinkParams;

use super::error::UrdfWarning;
use super::naming::{fill, NameMap};

/// A joint limit within this of ±π/2 is "the normal form's limit" (dragon_quad.json caveat).
const NORMAL_FORM_LIMIT_TOL: f64 = 1e-3;

/// `[joint_pitch, joint_yaw]` names of each joint.
pub(super) fn chain_names(names: &NameMap, n: usize) -> Vec<[String; 2]> {
    (1..n)
        .map(|i| [fill(&names.joint_pitch, i), fill(&names.joint_yaw, i)])
        .collect()
}

/// The built-in model's fixes (crate `aerolink_core::multilink::quad` docs), each warned.
pub(super) fn apply_fixes(
    links: &mut [LinkParams],
    bodies: &[[String; 4]],
    joints: &[[String; 2]],
    warnings: &mut Vec<UrdfWarning>,
) {
    let n = links.len();
    for (k, link) in links.iter_mut().enumerate() {
        let roll = link.gimbal.roll_module;
        if roll.validate("roll", k).is_err() {
            let mut fixed = roll;
            fixed.inertia[1][1] += ROLL_INERTIA_FIX;
            fixed.inertia[2][2] += ROLL_INERTIA_FIX;
            if fixed.validate("roll", k).is_ok() {
                link.gimbal.roll_module = fixed;
                link.body.inertia[1][1] -= ROLL_INERTIA_FIX;
                link.body.inertia[2][2] -= ROLL_INERTIA_FIX;
                warnings.push(UrdfWarning::RollInertiaFixed {
                    module: bodies[k][2].clone(),
                    link: bodies[k][0].clone(),
                    added: ROLL_INERTIA_FIX,
                });
            }
        }
        if k + 1 < n {
            let j = &mut link.joint;
            for (limits, name) in [
                (&mut j.pitch_limits, &joints[k][0]),
                (&mut j.yaw_limits, &joints[k][1]),
            ] {
                let read = *limits;
                let mut widened = false;
                for (side, sign) in [(0, -1.0), (1, 1.0)] {
                    let l: f64 = limits[side];
                    if (l * sign - core::f64::consts::FRAC_PI_2).abs() < NORMAL_FORM_LIMIT_TOL {
                        limits[side] = l + sign * JOINT_LIMIT_MARGIN;
                        widened = true;
                    }
                }
                if widened {
                    warnings.push(UrdfWarning::JointLimitWidened {
                        joint: name.clone(),
                        limits: read,
                        margin: JOINT_LIMIT_MARGIN,
                    });
                }
            }
        }
    }
}
