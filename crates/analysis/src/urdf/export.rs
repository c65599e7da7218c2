//! Export of a robot model: a clean URDF (through `urdf-rs`'s writer, shortest round-trip
//! number formatting, so that importing it gives the model back) and a MuJoCo MJCF model.

use aerolink_core::control::actuators::{
    ServoParams, SIM_JOINT_SERVO_DAMPING, SIM_JOINT_SERVO_STIFFNESS,
};
use aerolink_core::multilink::{RigidBodyParams, RobotParams};

use super::error::UrdfError;
use super::naming::fill;
use super::naming::NameMap;

fn urdf_inertial(b: &RigidBodyParams) -> urdf_rs::Inertial {
    let i = &b.inertia;
    urdf_rs::Inertial {
        origin: urdf_rs::Pose {
            xyz: urdf_rs::Vec3(b.cog),
            rpy: urdf_rs::Vec3([0.0; 3]),
        },
        mass: urdf_rs::Mass { value: b.mass },
        inertia: urdf_rs::Inertia {
            ixx: i[0][0],
            ixy: i[0][1],
            ixz: i[0][2],
            iyy: i[1][1],
            iyz: i[1][2],
            izz: i[2][2],
        },
    }
}

fn urdf_link(name: String, body: Option<&RigidBodyParams>) -> urdf_rs::Link {
    urdf_rs::Link {
        name,
        inertial: body.map(urdf_inertial).unwrap_or_default(),
        visual: Vec::new(),
        collision: Vec::new(),
    }
}

#[allow(clippy::too_many_arguments)]
fn urdf_joint(
    name: String,
    joint_type: urdf_rs::JointType,
    parent: &str,
    child: &str,
    xyz: [f64; 3],
    axis: [f64; 3],
    limits: [f64; 2],
    effort_velocity: [f64; 2],
) -> urdf_rs::Joint {
    urdf_rs::Joint {
        name,
        joint_type,
        origin: urdf_rs::Pose {
            xyz: urdf_rs::Vec3(xyz),
            rpy: urdf_rs::Vec3([0.0; 3]),
        },
        parent: urdf_rs::LinkName {
            link: parent.to_string(),
        },
        child: urdf_rs::LinkName {
            link: child.to_string(),
        },
        axis: urdf_rs::Axis {
            xyz: urdf_rs::Vec3(axis),
        },
        limit: urdf_rs::JointLimit {
            lower: limits[0],
            upper: limits[1],
            effort: effort_velocity[0],
            velocity: effort_velocity[1],
            acceleration: f64::INFINITY,
            deceleration: f64::INFINITY,
            jerk: f64::INFINITY,
        },
        calibration: None,
        dynamics: None,
        mimic: None,
        safety_controller: None,
    }
}

/// Writes `params` as a URDF with the default naming convention ([`NameMap`]) and no origin
/// rotations (the core's frames). Bodies: `link{i}`, `inter_joint{i}`, `gimbal{i}_roll_module`,
/// `gimbal{i}_pitch_module`, massless `thrust{i}`; the rotor joint's limits are the thrust
/// limits \[N\]; joint efforts/velocities are the model's max torque/speed (gimbals: 0, the model
/// has none). The parameters a URDF cannot hold (rotor mass and arm of DRAGON (15), base link,
/// gravity) go into the mapping file text returned second (write it beside the URDF as
/// `ROBOT.mapping.toml`).
pub fn to_urdf<const N: usize>(
    params: &RobotParams<N>,
    name: &str,
) -> Result<(String, String), UrdfError> {
    let names = NameMap::default();
    let mut links = Vec::new();
    let mut joints = Vec::new();
    let revolute = urdf_rs::JointType::Revolute;
    for (k, l) in params.links.iter().enumerate() {
        let i = k + 1;
        let link = fill(&names.link, i);
        let roll = format!("gimbal{i}_roll_module");
        let pitch = format!("gimbal{i}_pitch_module");
        let thrust = format!("thrust{i}");
        let g = &l.gimbal;
        links.push(urdf_link(link.clone(), Some(&l.body)));
        links.push(urdf_link(roll.clone(), Some(&g.roll_module)));
        links.push(urdf_link(pitch.clone(), Some(&g.pitch_module)));
        links.push(urdf_link(thrust.clone(), None));
        joints.push(urdf_joint(
            fill(&names.gimbal_roll, i),
            revolute.clone(),
            &link,
            &roll,
            g.roll_origin,
            [1.0, 0.0, 0.0],
            g.roll_limits,
            [0.0, 0.0],
        ));
        joints.push(urdf_joint(
            fill(&names.gimbal_pitch, i),
            revolute.clone(),
            &roll,
            &pitch,
            [0.0, 0.0, g.pitch_offset],
            [0.0, 1.0, 0.0],
            g.pitch_limits,
            [0.0, 0.0],
        ));
        joints.push(urdf_joint(
            fill(&names.rotor, i),
            urdf_rs::JointType::Continuous,
            &pitch,
            &thrust,
            [0.0; 3],
            [0.0, 0.0, 1.0],
            [g.thrust_min, g.thrust_max],
            [0.0, 0.0],
        ));
        if i < N {
            let j = &l.joint;
            let inter = format!("inter_joint{i}");
            links.push(urdf_link(inter.clone(), Some(&j.inter_joint)));
            let ev = [j.max_torque, j.max_speed];
            joints.push(urdf_joint(
                fill(&names.joint_pitch, i),
                revolute.clone(),
                &link,
                &inter,
                j.pitch_origin,
                j.pitch_axis,
                j.pitch_limits,
                ev,
            ));
            joints.push(urdf_joint(
                fill(&names.joint_yaw, i),
                revolute.clone(),
                &inter,
                &fill(&names.link, i + 1),
                j.yaw_origin,
                j.yaw_axis,
                j.yaw_limits,
                ev,
            ));
        }
    }
    let robot = urdf_rs::Robot {
        name: name.to_string(),
        version: None,
        links,
        joints,
        materials: Vec::new(),
    };
    let xml = urdf_rs::write_to_string(&robot).map_err(|e| UrdfError::Write {
        reason: e.to_string(),
    })?;
    let g0 = params.links.first().map(|l| l.gimbal);
    let (m, a) = g0
        .map(|g| (g.rotor_mass, g.rotor_arm))
        .unwrap_or((0.0, 0.0));
    let mapping = format!(
        "# Import options of {name}.urdf (written by `aerolink dragon export --format urdf`).\n\
         # The exported model is already fixed: import it as it is.\n\
         apply_fixes = false\n\
         rotor_mass = {m:?}\n\
         rotor_arm = {a:?}\n\
         base_link = {}\n\
         gravity = {:?}\n",
        params.base_link, params.gravity
    );
    Ok((xml, mapping))
}

/// Options of the MJCF export.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MjcfOptions {
    /// Physics time step \[s\], default 1e-3 (the simulator's 1 ms).
    pub timestep: f64,
    /// Gimbal servo gains of DRAGON (13)–(14) (k_p [1/s²], k_d [1/s]); written out as MuJoCo
    /// position actuators with `kp = k_p I`, `kv = k_d I` on each gimbal hinge, I the moving
    /// parts' inertia about that hinge at θ = 0 (`RobotParams::gimbal_axis_inertias`, as the
    /// rapier simulator's servo; the `inertia` field is not used).
    pub servo: ServoParams,
    /// Joint servo stiffness [N m/rad] and damping [N m s/rad] of the position actuators on the
    /// joint hinges, whose force is limited to the joint's `max_torque` (default 1000, 20: the
    /// servo of the rapier simulator, `SIM_JOINT_SERVO_STIFFNESS` / `_DAMPING`, so that both
    /// engines hold the joints alike; the source's Gazebo PID, dragon_quad.json
    /// `servos.joints.sim_pid`, is 50, 2 and lets the links sag 0.05 rad in the Fig. 6(c) pose).
    pub joint_kp: f64,
    /// See `joint_kp`.
    pub joint_kd: f64,
    /// Height of the root link's origin at the start \[m\] (default 1).
    pub start_height: f64,
}

impl Default for MjcfOptions {
    fn default() -> Self {
        Self {
            timestep: 1e-3,
            servo: ServoParams::default(),
            joint_kp: SIM_JOINT_SERVO_STIFFNESS,
            joint_kd: SIM_JOINT_SERVO_DAMPING,
            start_height: 1.0,
        }
    }
}

fn fmt3(v: &[f64; 3]) -> String {
    format!("{:?} {:?} {:?}", v[0], v[1], v[2])
}

fn inertial(b: &RigidBodyParams, indent: &str) -> String {
    let i = &b.inertia;
    format!(
        "{indent}<inertial pos=\"{}\" mass=\"{:?}\" fullinertia=\"{:?} {:?} {:?} {:?} {:?} {:?}\"/>\n",
        fmt3(&b.cog),
        b.mass,
        i[0][0],
        i[1][1],
        i[2][2],
        i[0][1],
        i[0][2],
        i[1][2]
    )
}

/// Writes `params` as a MuJoCo MJCF model: a free root body (`link1`), the chain as nested
/// bodies with hinge joints (`joint{i}_pitch` on `inter_joint{i}`, `joint{i}_yaw` on
/// `link{i+1}`), each gimbal as `gimbal{i}_roll_module` / `gimbal{i}_pitch_module` bodies with
/// hinges `gimbal{i}_roll` / `gimbal{i}_pitch`, a site `thrust{i}` at `{F_i}`, inertials exactly
/// the model's (`fullinertia`), no geoms and so no contacts. Actuators: position servos on the
/// gimbals (DRAGON (13) written out, see [`MjcfOptions::servo`]) and on the joints (force
/// limited to the joint's `max_torque`, see [`MjcfOptions::joint_kp`]), and one
/// thrust actuator `thrust{i}` per rotor (a force along the site's z, `ctrlrange` = thrust
/// limits \[N\]). Gravity is −z. The integrator is `implicitfast`: the actuators' damping is
/// integrated implicitly, as rapier's joint motors are (with the explicit Euler integrator the
/// stiff joint servos ring at the Nyquist frequency on the light end link).
pub fn to_mjcf<const N: usize>(
    params: &RobotParams<N>,
    name: &str,
    options: &MjcfOptions,
) -> Result<String, UrdfError> {
    let bad = |option: &'static str, v: f64| UrdfError::BadOption {
        option,
        reason: format!("must be a finite number > 0, got {v}"),
    };
    for (option, v) in [
        ("timestep", options.timestep),
        ("servo kp", options.servo.kp),
        ("joint kp", options.joint_kp),
        ("start height", options.start_height),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(option, v));
        }
    }
    for (option, v) in [
        ("servo kd", options.servo.kd),
        ("joint kd", options.joint_kd),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(bad(option, v));
        }
    }
    let mut out = String::new();
    out.push_str(&format!(
        "<!-- {name}: written by aerolink (`aerolink dragon export --format mjcf`). Inertials are the model's; no geoms, no contacts. -->\n\
         <mujoco model=\"{name}\">\n  <compiler angle=\"radian\" autolimits=\"true\"/>\n  \
         <option timestep=\"{:?}\" gravity=\"0 0 {:?}\" integrator=\"implicitfast\"/>\n  <worldbody>\n",
        options.timestep, -params.gravity
    ));
    let mut actuators = String::new();
    // Opening tags are nested: link1 > (gimbal, inter_joint1 > link2 > (gimbal, inter_joint2 > …)).
    let mut closing = Vec::new();
    let mut indent = String::from("    ");
    for (k, l) in params.links.iter().enumerate() {
        let i = k + 1;
        if k == 0 {
            out.push_str(&format!(
                "{indent}<body name=\"link1\" pos=\"0 0 {:?}\">\n{indent}  <freejoint name=\"root\"/>\n",
                options.start_height
            ));
        }
        let inner = format!("{indent}  ");
        out.push_str(&inertial(&l.body, &inner));
        let g = &l.gimbal;
        let (i_roll, i_pitch) = params.gimbal_axis_inertias(k, 0.0);
        out.push_str(&format!(
            "{inner}<body name=\"gimbal{i}_roll_module\" pos=\"{}\">\n\
             {inner}  <joint name=\"gimbal{i}_roll\" type=\"hinge\" axis=\"1 0 0\" range=\"{:?} {:?}\"/>\n",
            fmt3(&g.roll_origin),
            g.roll_limits[0],
            g.roll_limits[1]
        ));
        out.push_str(&inertial(&g.roll_module, &format!("{inner}  ")));
        out.push_str(&format!(
            "{inner}  <body name=\"gimbal{i}_pitch_module\" pos=\"0 0 {:?}\">\n\
             {inner}    <joint name=\"gimbal{i}_pitch\" type=\"hinge\" axis=\"0 1 0\" range=\"{:?} {:?}\"/>\n",
            g.pitch_offset, g.pitch_limits[0], g.pitch_limits[1]
        ));
        out.push_str(&inertial(&g.pitch_module, &format!("{inner}    ")));
        out.push_str(&format!(
            "{inner}    <site name=\"thrust{i}\" pos=\"0 0 0\"/>\n{inner}  </body>\n{inner}</body>\n"
        ));
        for (axis, inertia) in [("roll", i_roll), ("pitch", i_pitch)] {
            actuators.push_str(&format!(
                "    <position name=\"gimbal{i}_{axis}\" joint=\"gimbal{i}_{axis}\" kp=\"{:?}\" kv=\"{:?}\"/>\n",
                options.servo.kp * inertia,
                options.servo.kd * inertia
            ));
        }
        actuators.push_str(&format!(
            "    <general name=\"thrust{i}\" site=\"thrust{i}\" gear=\"0 0 1 0 0 0\" ctrlrange=\"{:?} {:?}\"/>\n",
            g.thrust_min, g.thrust_max
        ));
        if i < N {
            let j = &l.joint;
            out.push_str(&format!(
                "{inner}<body name=\"inter_joint{i}\" pos=\"{}\">\n\
                 {inner}  <joint name=\"joint{i}_pitch\" type=\"hinge\" axis=\"{}\" range=\"{:?} {:?}\"/>\n",
                fmt3(&j.pitch_origin),
                fmt3(&j.pitch_axis),
                j.pitch_limits[0],
                j.pitch_limits[1]
            ));
            out.push_str(&inertial(&j.inter_joint, &format!("{inner}  ")));
            out.push_str(&format!(
                "{inner}  <body name=\"link{}\" pos=\"{}\">\n\
                 {inner}    <joint name=\"joint{i}_yaw\" type=\"hinge\" axis=\"{}\" range=\"{:?} {:?}\"/>\n",
                i + 1,
                fmt3(&j.yaw_origin),
                fmt3(&j.yaw_axis),
                j.yaw_limits[0],
                j.yaw_limits[1]
            ));
            for axis in ["pitch", "yaw"] {
                actuators.push_str(&format!(
                    "    <position name=\"joint{i}_{axis}\" joint=\"joint{i}_{axis}\" kp=\"{:?}\" kv=\"{:?}\" forcerange=\"{:?} {:?}\"/>\n",
                    options.joint_kp, options.joint_kd, -j.max_torque, j.max_torque
                ));
            }
            closing.push(format!("{inner}  </body>\n{inner}</body>\n"));
            indent = format!("{inner}  ");
        }
    }
    out.push_str("    </body>\n");
    // The opening order above nests link{i+1} inside inter_joint{i} inside link{i}; the closing
    // tags of inter_joint{i} and link{i+1} come innermost first.
    let mut tail = String::new();
    for c in closing.iter().rev() {
        tail.push_str(c);
    }
    // `</body>` of link1 was written; the nested pairs close before it.
    let pos = out.len() - "    </body>\n".len();
    out.insert_str(pos, &tail);
    out.push_str("  </worldbody>\n  <actuator>\n");
    out.push_str(&actuators);
    out.push_str("  </actuator>\n</mujoco>\n");
    Ok(out)
}
