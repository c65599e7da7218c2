//! URDF import of the original quad DRAGON (`shared/data/dragon_quad_2021.urdf`): its total mass
//! is the URDF's sum of masses (every dummy link lumped in); with the dummies left out it equals
//! the core's built-in `DRAGON_QUAD` (before its documented fixes) in CoG, I_Σ, p_Fi and Q at the
//! normal form and in the Fig. 6(c) pose, and after the same fixes it gives the same hover
//! allocation; an extra module bolted on link 2 is lumped as a hand computation says; the URDF
//! and MJCF exports hold the model exactly; malformed variants are refused naming the element.

use aerolink_analysis::urdf::{
    parse_urdf, to_mjcf, to_urdf, ImportOptions, MjcfOptions, UrdfError, UrdfWarning,
};
use aerolink_core::control::allocation::{AllocationRequest, Allocator, AllocatorConfig, Command};
use aerolink_core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
use aerolink_core::multilink::wrench::wrench_matrix;
use aerolink_core::multilink::{JointAngles, Kinematics, RobotModel, RobotParams, DRAGON_QUAD};
use nalgebra::Matrix3;

use crate::common::{edit_after, quad_model, quad_urdf_text};

fn without_dummies() -> ImportOptions {
    ImportOptions {
        leave_out_below: Some(1e-3),
        apply_fixes: false,
        ..ImportOptions::default()
    }
}

#[test]
fn the_imported_quad_weighs_what_the_urdf_says() {
    let text = quad_urdf_text();
    // Independent sum: every <mass value> of the file, read by urdf-rs without the importer.
    let robot = urdf_rs::read_from_string(&text).unwrap();
    let sum: f64 = robot.links.iter().map(|l| l.inertial.mass.value).sum();
    assert!((sum - 7.35519).abs() < 1e-12, "{sum}");
    let imported = parse_urdf(&text, &ImportOptions::default()).unwrap();
    assert_eq!(imported.link_count(), 4);
    assert!((imported.total_mass() - 7.35519).abs() < 1e-12);
    let model = imported.model::<4>().unwrap();
    assert!((model.total_mass() - 7.35519).abs() < 1e-12);
    // root, fc, thrust{i}, edf{i}_left/right: 14 links lumped, 0.5 g together.
    let mut lumped: Vec<&str> = imported.lumped.iter().map(|(l, _)| l.as_str()).collect();
    lumped.sort_unstable();
    assert_eq!(lumped.len(), 14, "{lumped:?}");
    for name in ["root", "fc", "thrust3", "edf2_left", "edf4_right"] {
        assert!(lumped.contains(&name), "{name} not lumped: {lumped:?}");
    }
    assert!(imported
        .lumped
        .iter()
        .any(|(l, into)| l == "fc" && into == "link2"));
    assert!(imported
        .lumped
        .iter()
        .any(|(l, into)| l == "thrust1" && into == "gimbal1_pitch_module"));
}

#[test]
fn the_data_caveats_are_fixed_and_warned_naming_the_element() {
    let imported = parse_urdf(&quad_urdf_text(), &ImportOptions::default()).unwrap();
    let w = &imported.warnings;
    for i in 1..=4 {
        assert!(
            w.iter().any(
                |w| matches!(w, UrdfWarning::RollInertiaFixed { module, link, .. }
                if *module == format!("gimbal{i}_roll_module") && *link == format!("link{i}"))
            ),
            "{w:?}"
        );
    }
    for i in 1..=3 {
        for axis in ["pitch", "yaw"] {
            let name = format!("joint{i}_{axis}");
            let n = w
                .iter()
                .filter(
                    |w| matches!(w, UrdfWarning::JointLimitWidened { joint, .. } if *joint == name),
                )
                .count();
            assert_eq!(n, 1, "{name}: {w:?}");
        }
    }
    assert!(w
        .iter()
        .any(|w| matches!(w, UrdfWarning::RotorDefaults { .. })));
    // Without the fixes the model is refused, naming the roll module.
    let raw = parse_urdf(
        &quad_urdf_text(),
        &ImportOptions {
            apply_fixes: false,
            ..ImportOptions::default()
        },
    )
    .unwrap();
    let e = raw.model::<4>().unwrap_err();
    assert!(e.to_string().contains("gimbal1_roll_module"), "{e}");
}

/// Gimbal angles of the Fig. 6(c) hover of the built-in quad (its allocation).
fn fig6c_hover(model: &RobotModel<4>) -> Command<4> {
    hover(model, &fig6c_attitude())
}

fn hover(model: &RobotModel<4>, attitude: &Matrix3<f64>) -> Command<4> {
    let q = JointAngles::<4>::from_slice(&NORMAL_FORM).unwrap();
    let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4]).unwrap();
    let mut allocator = Allocator::new(AllocatorConfig {
        roll_offset_rate: f64::INFINITY,
        ..AllocatorConfig::default()
    });
    let mut command = Command::default();
    let request = AllocationRequest::wrench(model.gravity_wrench(attitude));
    allocator
        .allocate(model, &kin, &request, &mut command)
        .unwrap();
    command
}

fn assert_same_kinematics(
    a: &RobotParams<4>,
    b: &RobotParams<4>,
    phi: &[f64; 4],
    theta: &[f64; 4],
) {
    let q = JointAngles::<4>::from_slice(&NORMAL_FORM).unwrap();
    let ka = Kinematics::compute(a, &q, phi, theta).unwrap();
    let kb = Kinematics::compute(b, &q, phi, theta).unwrap();
    let tol = 1e-9;
    assert!((ka.total_mass - kb.total_mass).abs() < tol);
    assert!((ka.cog_in_root - kb.cog_in_root).norm() < tol, "CoG");
    assert!(
        (ka.inertia - kb.inertia).norm() < tol,
        "I_Σ {} vs {}",
        ka.inertia,
        kb.inertia
    );
    for i in 0..4 {
        assert!(
            (ka.rotor_positions[i] - kb.rotor_positions[i]).norm() < tol,
            "p_F{i}"
        );
    }
    assert!((wrench_matrix(&ka) - wrench_matrix(&kb)).norm() < tol, "Q");
}

#[test]
fn without_dummies_it_equals_the_built_in_quad_before_its_fixes() {
    let imported = parse_urdf(&quad_urdf_text(), &without_dummies()).unwrap();
    assert!((imported.total_mass() - 7.35469).abs() < 1e-12);
    assert!((imported.total_mass() - DRAGON_QUAD.total_mass()).abs() < 1e-12);
    let left_out = imported
        .warnings
        .iter()
        .filter(|w| matches!(w, UrdfWarning::LeftOut { .. }))
        .count();
    assert_eq!(left_out, 14);
    let raw = imported.params::<4>().unwrap();
    // Before the fixes: the source's roll inertia (iyy 5e-4), the core's has 2e-4 moved onto it.
    assert_eq!(raw.links[0].gimbal.roll_module.inertia[1][1], 0.0005);
    assert!((DRAGON_QUAD.links[0].gimbal.roll_module.inertia[1][1] - 0.0007).abs() < 1e-15);
    // Normal form with level gimbals, the Fig. 6(c) pose's hover gimbal angles, and an
    // arbitrary gimbal pose (the CoG and I_Σ depend on φ, θ through the gimbal modules).
    let fig6c = fig6c_hover(&quad_model());
    assert!(fig6c.phi.iter().any(|p| p.abs() > 1e-3), "{:?}", fig6c.phi);
    for (phi, theta) in [
        ([0.0; 4], [0.0; 4]),
        (fig6c.phi, fig6c.theta),
        ([0.3, -0.7, 1.1, -0.2], [-0.4, 0.25, 0.6, -1.0]),
    ] {
        assert_same_kinematics(&raw, &DRAGON_QUAD, &phi, &theta);
    }
}

#[test]
fn after_the_same_fixes_the_hover_allocation_is_the_built_in_quads() {
    let options = ImportOptions {
        apply_fixes: true,
        ..without_dummies()
    };
    let model = parse_urdf(&quad_urdf_text(), &options)
        .unwrap()
        .model::<4>()
        .unwrap();
    let built_in = quad_model();
    for attitude in [Matrix3::identity(), fig6c_attitude()] {
        let a = hover(&model, &attitude);
        let b = hover(&built_in, &attitude);
        for i in 0..4 {
            assert!(
                (a.lambda[i] - b.lambda[i]).abs() < 1e-9,
                "{:?} vs {:?}",
                a.lambda,
                b.lambda
            );
            assert!((a.phi[i] - b.phi[i]).abs() < 1e-9);
            assert!((a.theta[i] - b.theta[i]).abs() < 1e-9);
        }
    }
}

#[test]
fn an_extra_module_on_link_2_is_lumped_as_a_hand_computation_says() {
    // A 0.3 kg lidar at [0.3, 0, 0.1] in link2, turned by yaw π/2, its own CoG at [0.02, 0, 0]
    // and principal inertia diag(a, b, c) in its frame.
    let (m2, a, b, c) = (0.3, 1e-4, 2e-4, 3e-4);
    let module = format!(
        r#"<link name="lidar"><inertial><origin xyz="0.02 0 0" rpy="0 0 0"/><mass value="{m2}"/>
        <inertia ixx="{a}" ixy="0" ixz="0" iyy="{b}" iyz="0" izz="{c}"/></inertial></link>
        <joint name="lidar_mount" type="fixed"><parent link="link2"/><child link="lidar"/>
        <origin xyz="0.3 0 0.1" rpy="0 0 1.5707963267948966"/></joint>
        </robot>"#
    );
    let text = quad_urdf_text().replace("</robot>", &module);
    let body = parse_urdf(&text, &without_dummies()).unwrap().links[1].body;
    // By hand: yaw π/2 maps the lidar's x to link2's y, so its CoG is at [0.3, 0.02, 0.1] and
    // its inertia in link2 axes is diag(b, a, c).
    let m1 = 1.07879;
    let c1 = [0.22392, -0.00498, -0.01407];
    let c2 = [0.3, 0.02, 0.1];
    let m = m1 + m2;
    let cog = [
        (m1 * c1[0] + m2 * c2[0]) / m,
        (m1 * c1[1] + m2 * c2[1]) / m,
        (m1 * c1[2] + m2 * c2[2]) / m,
    ];
    let i1 = [
        [0.0018, -0.001, -0.0007],
        [-0.001, 0.0219, 0.0001],
        [-0.0007, 0.0001, 0.0211],
    ];
    let i2 = [[b, 0.0, 0.0], [0.0, a, 0.0], [0.0, 0.0, c]];
    let d1 = [c1[0] - cog[0], c1[1] - cog[1], c1[2] - cog[2]];
    let d2 = [c2[0] - cog[0], c2[1] - cog[1], c2[2] - cog[2]];
    let steiner = |mass: f64, d: &[f64; 3], r: usize, s: usize| {
        let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        mass * (if r == s { dd } else { 0.0 } - d[r] * d[s])
    };
    assert!((body.mass - m).abs() < 1e-12);
    for r in 0..3 {
        assert!((body.cog[r] - cog[r]).abs() < 1e-12, "cog {r}");
        for s in 0..3 {
            let want = i1[r][s] + i2[r][s] + steiner(m1, &d1, r, s) + steiner(m2, &d2, r, s);
            assert!((body.inertia[r][s] - want).abs() < 1e-12, "I[{r}][{s}]");
        }
    }
    // The model takes the module's weight: total mass grows by 0.3 kg.
    let with = parse_urdf(&text, &ImportOptions::default()).unwrap();
    assert!((with.total_mass() - (7.35519 + m2)).abs() < 1e-12);
}

#[test]
fn the_urdf_export_round_trips_through_the_importer() {
    let model = quad_model();
    let (xml, mapping) = to_urdf(model.params(), "dragon_quad").unwrap();
    let options: ImportOptions = toml::from_str(&mapping).unwrap();
    let back = parse_urdf(&xml, &options).unwrap();
    assert!(back.warnings.is_empty(), "{:?}", back.warnings);
    let p = back.params::<4>().unwrap();
    let (a, b) = (&p, model.params());
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-12;
    let body_close = |x: &aerolink_core::multilink::RigidBodyParams,
                      y: &aerolink_core::multilink::RigidBodyParams| {
        close(x.mass, y.mass)
            && (0..3).all(|r| close(x.cog[r], y.cog[r]))
            && (0..3).all(|r| (0..3).all(|s| close(x.inertia[r][s], y.inertia[r][s])))
    };
    assert_eq!(a.base_link, b.base_link);
    assert!(close(a.gravity, b.gravity));
    for (k, (x, y)) in a.links.iter().zip(b.links.iter()).enumerate() {
        assert!(body_close(&x.body, &y.body), "link {k}");
        assert!(body_close(&x.gimbal.roll_module, &y.gimbal.roll_module));
        assert!(body_close(&x.gimbal.pitch_module, &y.gimbal.pitch_module));
        let (mut gx, gy) = (x.gimbal, y.gimbal);
        (gx.roll_module, gx.pitch_module) = (gy.roll_module, gy.pitch_module);
        assert_eq!(gx, gy, "gimbal {k}");
        if k < 3 {
            assert!(body_close(&x.joint.inter_joint, &y.joint.inter_joint));
            let (mut jx, jy) = (x.joint, y.joint);
            jx.inter_joint = jy.inter_joint;
            assert_eq!(jx, jy, "joint {k}");
        }
    }
    RobotModel::new(p).unwrap();
}

#[test]
fn the_mjcf_export_holds_the_models_inertials_and_one_thrust_per_rotor() {
    let model = quad_model();
    let xml = to_mjcf(model.params(), "dragon_quad", &MjcfOptions::default()).unwrap();
    // Well-formed: every opened body is closed (a check independent of the writer's nesting).
    assert_eq!(
        xml.matches("<body ").count(),
        xml.matches("</body>").count()
    );
    assert_eq!(xml.matches("<body ").count(), 4 + 3 + 8);
    assert_eq!(xml.matches("<general name=\"thrust").count(), 4);
    assert_eq!(xml.matches("<freejoint").count(), 1);
    assert!(!xml.contains("<geom"));
    // Total mass of the inertials written equals the model's.
    let mass: f64 = xml
        .split("mass=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap().parse::<f64>().unwrap())
        .sum();
    assert!((mass - model.total_mass()).abs() < 1e-12);
    assert!(matches!(
        to_mjcf(
            model.params(),
            "x",
            &MjcfOptions {
                timestep: 0.0,
                ..MjcfOptions::default()
            }
        ),
        Err(UrdfError::BadOption { .. })
    ));
}

/// Malformed variants of the real file (string edits), each with the element its error names.
pub fn malformed_variants() -> Vec<(&'static str, String, &'static str)> {
    let t = quad_urdf_text();
    let add = |extra: &str| t.replace("</robot>", &format!("{extra}</robot>"));
    vec![
        (
            "a missing link",
            t.replace("<link name=\"link3\">", "<link name=\"link3_renamed\">"),
            "link3",
        ),
        (
            "a cycle",
            edit_after(
                &t,
                "<joint name=\"root_joint\"",
                "<parent link=\"root\"/>",
                "<parent link=\"link4\"/>",
            ),
            "cycle",
        ),
        (
            "two parents",
            add(
                r#"<joint name="extra_mount" type="fixed"><parent link="link1"/><child link="fc"/></joint>"#,
            ),
            "fc",
        ),
        (
            "two children on a chain body",
            add(
                r#"<link name="hook"/><joint name="hook_joint" type="revolute"><parent link="gimbal2_roll_module"/><child link="hook"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>"#,
            ),
            "hook_joint",
        ),
        (
            "a moving joint outside the convention",
            add(
                r#"<link name="cam"/><joint name="cam_joint" type="revolute"><parent link="fc"/><child link="cam"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>"#,
            ),
            "cam_joint",
        ),
        ("two roots", add(r#"<link name="orphan"/>"#), "orphan"),
        (
            "an inertia that is not positive definite",
            edit_after(
                &t,
                "<link name=\"link3\">",
                "ixx=\"0.0015\"",
                "ixx=\"-0.0015\"",
            ),
            "link3",
        ),
        (
            "a principal-moment triangle violation after lumping",
            edit_after(
                &t,
                "<link name=\"inter_joint2\">",
                "izz=\"0.0001\"",
                "izz=\"0.0003\"",
            ),
            "inter_joint2",
        ),
        (
            "one link only (N outside 2..=8)",
            t.replace("\"link2\"", "\"linkB\""),
            "link2",
        ),
        (
            "a non-finite mass",
            edit_after(
                &t,
                "<link name=\"link4\">",
                "<mass value=\"0.7383\"/>",
                "<mass value=\"NaN\"/>",
            ),
            "link4",
        ),
        (
            "a negative mass",
            edit_after(
                &t,
                "<link name=\"thrust3\">",
                "<mass value=\"0.0001\"/>",
                "<mass value=\"-0.0001\"/>",
            ),
            "thrust3",
        ),
        (
            "a non-finite origin",
            edit_after(
                &t,
                "<joint name=\"joint2_pitch\"",
                "xyz=\"0.424 0 0\"",
                "xyz=\"inf 0 0\"",
            ),
            "joint2_pitch",
        ),
        (
            "a non-finite limit",
            edit_after(
                &t,
                "<joint name=\"gimbal3_roll\"",
                "upper=\"3.14\"",
                "upper=\"NaN\"",
            ),
            "gimbal3_roll",
        ),
        (
            "an unsupported joint type",
            edit_after(
                &t,
                "<joint name=\"gimbal3_pitch\"",
                "type=\"revolute\"",
                "type=\"prismatic\"",
            ),
            "gimbal3_pitch",
        ),
        (
            "a floating module",
            edit_after(
                &t,
                "<joint name=\"fc_joint\"",
                "type=\"fixed\"",
                "type=\"floating\"",
            ),
            "fc_joint",
        ),
        (
            "a chain joint of the wrong type",
            edit_after(
                &t,
                "<joint name=\"joint2_pitch\"",
                "type=\"revolute\"",
                "type=\"continuous\"",
            ),
            "joint2_pitch",
        ),
        (
            "a missing gimbal joint",
            t.replace("name=\"gimbal4_roll\"", "name=\"gimbal4_rollx\""),
            "gimbal4_roll",
        ),
        (
            "a gimbal roll axis off the link axis",
            edit_after(
                &t,
                "<joint name=\"gimbal2_roll\"",
                "<axis xyz=\"1 0 0\"/>",
                "<axis xyz=\"0 1 0\"/>",
            ),
            "gimbal2_roll",
        ),
        (
            "a gimbal pitch offset off the roll frame's z",
            edit_after(
                &t,
                "<joint name=\"gimbal2_pitch\"",
                "xyz=\"0 0 0.037\"",
                "xyz=\"0.01 0 0.037\"",
            ),
            "gimbal2_pitch",
        ),
        (
            "a thrust frame off the gimbal pitch frame",
            edit_after(
                &t,
                "<joint name=\"rotor1\"",
                "xyz=\"0 0 0\"",
                "xyz=\"0 0 0.05\"",
            ),
            "rotor1",
        ),
        (
            "thrust limits that are not 0 <= lower < upper",
            edit_after(&t, "<joint name=\"rotor2\"", "lower=\"2\"", "lower=\"40\""),
            "rotor2",
        ),
        (
            "joint limits lower > upper",
            edit_after(
                &t,
                "<joint name=\"joint1_pitch\"",
                "lower=\"-1.5707963267948966\"",
                "lower=\"2\"",
            ),
            "joint1_pitch",
        ),
        (
            "a zero axis",
            edit_after(
                &t,
                "<joint name=\"joint3_yaw\"",
                "<axis xyz=\"0 0 1\"/>",
                "<axis xyz=\"0 0 0\"/>",
            ),
            "joint3_yaw",
        ),
        (
            "a zero joint effort",
            edit_after(
                &t,
                "<joint name=\"joint2_yaw\"",
                "effort=\"10.0\"",
                "effort=\"0\"",
            ),
            "joint2_yaw",
        ),
        (
            "a duplicate link",
            t.replace("<link name=\"edf2_left\">", "<link name=\"edf1_left\">"),
            "edf1_left",
        ),
        (
            "a duplicate joint",
            t.replace(
                "<joint name=\"edf2_left_mount\"",
                "<joint name=\"edf1_left_mount\"",
            ),
            "edf1_left_mount",
        ),
        (
            "a joint naming a missing parent",
            edit_after(
                &t,
                "<joint name=\"fc_joint\"",
                "<parent link=\"link2\"/>",
                "<parent link=\"link9\"/>",
            ),
            "link9",
        ),
        (
            "an unknown joint type",
            edit_after(
                &t,
                "<joint name=\"joint1_yaw\"",
                "type=\"revolute\"",
                "type=\"hinge\"",
            ),
            "joint1_yaw",
        ),
    ]
}

#[test]
fn malformed_variants_are_refused_naming_the_element() {
    let variants = malformed_variants();
    assert!(variants.len() >= 20);
    for (what, text, needle) in variants {
        let result = parse_urdf(&text, &ImportOptions::default()).and_then(|r| r.into_any());
        match result {
            Ok(_) => panic!("{what}: accepted"),
            Err(e) => {
                let msg = e.to_string();
                assert!(
                    msg.contains(needle),
                    "{what}: {msg:?} does not name {needle}"
                );
            }
        }
    }
}

#[test]
fn a_mapping_reads_a_robot_with_other_names() {
    let renamed = quad_urdf_text()
        .replace("\"link", "\"arm")
        .replace("gimbal", "vec")
        .replace("\"rotor", "\"prop");
    assert!(parse_urdf(&renamed, &ImportOptions::default()).is_err());
    let options: ImportOptions = toml::from_str(
        "leave_out_below = 0.001\napply_fixes = false\n[names]\nlink = \"arm{i}\"\n\
         gimbal_roll = \"vec{i}_roll\"\ngimbal_pitch = \"vec{i}_pitch\"\nrotor = \"prop{i}\"\n",
    )
    .unwrap();
    let p = parse_urdf(&renamed, &options)
        .unwrap()
        .params::<4>()
        .unwrap();
    let q = JointAngles::<4>::from_slice(&NORMAL_FORM).unwrap();
    let a = Kinematics::compute(&p, &q, &[0.0; 4], &[0.0; 4]).unwrap();
    let b = Kinematics::compute(&DRAGON_QUAD, &q, &[0.0; 4], &[0.0; 4]).unwrap();
    assert!((a.inertia - b.inertia).norm() < 1e-9);
    assert!(toml::from_str::<ImportOptions>("colour = 1").is_err());
}

#[test]
fn origin_rotations_are_carried_into_the_children() {
    // The same robot written with link2's frame turned by Rx(π): the yaw joint's origin gets
    // rpy (π, 0, 0) and axis −z (the same physical axis), link2's inertial and the origins of
    // its children are written in the turned frame (y, z negated) with rpy (π, 0, 0) so that
    // the children's frames stay where they were. Every kinematic output must be unchanged.
    let pi = "3.141592653589793";
    let t = quad_urdf_text();
    let t = edit_after(
        &t,
        "<joint name=\"joint1_yaw\"",
        "rpy=\"0 0 0\"",
        &format!("rpy=\"{pi} 0 0\""),
    );
    let t = edit_after(
        &t,
        "<joint name=\"joint1_yaw\"",
        "<axis xyz=\"0 0 1\"/>",
        "<axis xyz=\"0 0 -1\"/>",
    );
    let t = edit_after(
        &t,
        "<link name=\"link2\">",
        "<origin rpy=\"0 0 0\" xyz=\"0.22392 -0.004980000000000001 -0.014070000000000001\"/>",
        &format!(
            "<origin rpy=\"{pi} 0 0\" xyz=\"0.22392 0.004980000000000001 0.014070000000000001\"/>"
        ),
    );
    let t = edit_after(
        &t,
        "<joint name=\"gimbal2_roll\"",
        "rpy=\"0 0 0\"",
        &format!("rpy=\"{pi} 0 0\""),
    );
    let t = edit_after(
        &t,
        "<joint name=\"joint2_pitch\"",
        "rpy=\"0 0 0\"",
        &format!("rpy=\"{pi} 0 0\""),
    );
    let t = edit_after(
        &t,
        "<joint name=\"fc_joint\"",
        "<origin rpy=\"0 0 0\" xyz=\"0.316 -0.004 0.043\"/>",
        &format!("<origin rpy=\"{pi} 0 0\" xyz=\"0.316 0.004 -0.043\"/>"),
    );
    let options = ImportOptions {
        apply_fixes: false,
        ..ImportOptions::default()
    };
    let turned = parse_urdf(&t, &options).unwrap().params::<4>().unwrap();
    let plain = parse_urdf(&quad_urdf_text(), &options)
        .unwrap()
        .params::<4>()
        .unwrap();
    assert_ne!(turned, plain, "the edit must change the file's frames");
    for (phi, theta) in [
        ([0.0; 4], [0.0; 4]),
        ([0.3, -0.7, 1.1, -0.2], [-0.4, 0.25, 0.6, -1.0]),
    ] {
        assert_same_kinematics(&turned, &plain, &phi, &theta);
    }
}
