//! Conversion of the chain to the core's [`LinkParams`]: each chain body lumped and its data
//! re-expressed in the core's frames (origin rotations carried into the child), the joint axes
//! and origins checked against the DRAGON model, the limits read.

use aerolink_core::multilink::{GimbalParams, JointParams, LinkParams};
use nalgebra::{Matrix3, Vector3};

use super::chain::Chain;
use super::checks::{expect_axis, limits, positive_limit, unit_axis, v3, GEOMETRY_TOL};
use super::clusters::{Clusters, Lumper};
use super::error::UrdfError;
use super::lump::Pose;
use super::naming::{fill, NameMap};

/// The links of `chain` in the core's frames, root first.
pub(super) fn chain_links(
    chain: &Chain<'_>,
    names: &NameMap,
    clusters: &Clusters,
    lumper: &mut Lumper<'_>,
    rotor_mass: f64,
    rotor_arm: f64,
) -> Result<Vec<LinkParams>, UrdfError> {
    let n = chain.n;
    let bodies = &chain.bodies;
    // Carried rotation: URDF frame of a chain body = core frame · carry.
    let mut carry = Matrix3::identity();
    let mut links = Vec::with_capacity(n);
    for (k, lj) in chain.links.iter().enumerate() {
        let [link_name, inter_name, roll_name, pitch_name] = &bodies[k];
        let body = lumper.lump(link_name).transformed(&Pose {
            r: carry,
            p: Vector3::zeros(),
        });
        // Gimbal roll.
        let o = clusters.origin_in(lj.roll, link_name)?;
        let roll_axis = carry * o.r * unit_axis(lj.roll)?;
        expect_axis(lj.roll, &roll_axis, Vector3::x(), "the link's +x axis")?;
        let roll_origin = carry * o.p;
        let roll_carry = carry * o.r;
        let roll_module = lumper.lump(roll_name).transformed(&Pose {
            r: roll_carry,
            p: Vector3::zeros(),
        });
        // Gimbal pitch.
        let o = clusters.origin_in(lj.pitch, roll_name)?;
        let pitch_axis = roll_carry * o.r * unit_axis(lj.pitch)?;
        expect_axis(
            lj.pitch,
            &pitch_axis,
            Vector3::y(),
            "the roll frame's +y axis",
        )?;
        let offset = roll_carry * o.p;
        if offset.x.abs() > GEOMETRY_TOL || offset.y.abs() > GEOMETRY_TOL {
            return Err(UrdfError::UnsupportedGeometry {
                joint: lj.pitch.name.clone(),
                what: format!(
                    "origin [{:.6}, {:.6}, {:.6}] in the roll frame; the DRAGON model needs an offset along z only",
                    offset.x, offset.y, offset.z
                ),
            });
        }
        let f_carry = roll_carry * o.r;
        let pitch_module = lumper.lump(pitch_name).transformed(&Pose {
            r: f_carry,
            p: Vector3::zeros(),
        });
        // Rotor: the thrust frame must be {F_i}, the thrust along its z.
        let o = clusters.origin_in(lj.rotor, pitch_name)?;
        let thrust_axis = f_carry * o.r * unit_axis(lj.rotor)?;
        expect_axis(
            lj.rotor,
            &thrust_axis,
            Vector3::z(),
            "the gimbal pitch frame's +z axis",
        )?;
        if (f_carry * o.p).norm() > GEOMETRY_TOL {
            return Err(UrdfError::UnsupportedGeometry {
                joint: lj.rotor.name.clone(),
                what: "origin is off the gimbal pitch axis; the thrust must act at {F_i}".into(),
            });
        }
        let thrust = limits(lj.rotor)?;
        if !(thrust[0] >= 0.0 && thrust[1] > thrust[0]) {
            return Err(UrdfError::BadLimits {
                joint: lj.rotor.name.clone(),
                lower: thrust[0],
                upper: thrust[1],
                hint: " (thrust limits [N] need 0 <= lower < upper)",
            });
        }
        let gimbal = GimbalParams {
            roll_origin: v3(&roll_origin),
            pitch_offset: offset.z,
            roll_module: roll_module.to_params(),
            pitch_module: pitch_module.to_params(),
            thrust_min: thrust[0],
            thrust_max: thrust[1],
            roll_limits: limits(lj.roll)?,
            pitch_limits: limits(lj.pitch)?,
            rotor_mass,
            rotor_arm,
        };
        let joint =
            match lj.joint {
                Some((jp, jy)) => {
                    let o = clusters.origin_in(jp, link_name)?;
                    let pitch_axis = carry * o.r * unit_axis(jp)?;
                    let pitch_origin = carry * o.p;
                    let inter_carry = carry * o.r;
                    let inter = lumper.lump(inter_name).transformed(&Pose {
                        r: inter_carry,
                        p: Vector3::zeros(),
                    });
                    let o = clusters.origin_in(jy, inter_name)?;
                    let next = fill(&names.link, k + 2);
                    if jy.child.link != next {
                        return Err(UrdfError::WrongConnection {
                            joint: jy.name.clone(),
                            field: "child",
                            found: jy.child.link.clone(),
                            expected: next,
                        });
                    }
                    let yaw_axis = inter_carry * o.r * unit_axis(jy)?;
                    let yaw_origin = inter_carry * o.p;
                    carry = inter_carry * o.r;
                    let effort = positive_limit(jp, "effort", jp.limit.effort)?
                        .min(positive_limit(jy, "effort", jy.limit.effort)?);
                    let speed = positive_limit(jp, "velocity", jp.limit.velocity)?
                        .min(positive_limit(jy, "velocity", jy.limit.velocity)?);
                    JointParams {
                        pitch_origin: v3(&pitch_origin),
                        pitch_axis: v3(&pitch_axis),
                        yaw_origin: v3(&yaw_origin),
                        yaw_axis: v3(&yaw_axis),
                        inter_joint: inter.to_params(),
                        pitch_limits: limits(jp)?,
                        yaw_limits: limits(jy)?,
                        max_torque: effort,
                        max_speed: speed,
                    }
                }
                // The last link has no joint after it: the core ignores this value.
                None => aerolink_core::multilink::quad::JOINT,
            };
        links.push(LinkParams {
            body: body.to_params(),
            gimbal,
            joint,
        });
    }
    Ok(links)
}
