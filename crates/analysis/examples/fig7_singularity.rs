//! Issue 15, item 5: the guaranteed minimum control force and torque with φ fixed,
//! f'_min and τ'_min (DRAGON (77)–(81)), in the Fig. 6(c)/Fig. 7 pose before and after the
//! singularity avoidance of Sec. 3.6.2 (DRAGON (86)–(89)), and what moves them: Δφ, the pivot
//! rotor, the robot's mass.
//!
//! `cargo run --release -p aerolink-analysis --example fig7_singularity`
//!
//! Units: the generators of eq. 77–78 are unit vectors, so f'_min is dimensionless (N per N of
//! thrust, the full polygon of eq. 5 has f_min = N_r = 4) and τ'_min is in m (N m per N). The
//! paper prints them as N and N m.

use aerolink_core::control::allocation::solver::{solve_min_norm, RotorFreedom};
use aerolink_core::control::allocation::{AllocationRequest, Allocator, AllocatorConfig, Command};
use aerolink_core::multilink::feasibility::{
    f_min_fixed_phi_thrust_projection, f_min_fixed_phi_with_up, tau_min_fixed_phi,
};
use aerolink_core::multilink::quad::{fig6c_attitude, NORMAL_FORM};
use aerolink_core::multilink::{JointAngles, Kinematics, RobotModel, RobotParams, DRAGON_QUAD};
use nalgebra::{Vector3, Vector6};

type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// Hover wrench of Fig. 7 in the CoG frame: w_tr = [Rᵀ(0, 0, m g), 0].
fn hover(model: &RobotModel<4>) -> Vector6<f64> {
    let f =
        fig6c_attitude().transpose() * Vector3::new(0.0, 0.0, model.total_mass() * model.gravity());
    Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0)
}

/// (f'_min, τ'_min, φ, roll offset) of the allocator's command.
fn allocate(model: &RobotModel<4>, config: AllocatorConfig) -> Res<(f64, f64, [f64; 4], f64, f64)> {
    let q = JointAngles::from_slice(&NORMAL_FORM)?;
    let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4])?;
    let w = hover(model);
    let mut allocator = Allocator::new(AllocatorConfig {
        roll_offset_rate: f64::INFINITY,
        ..config
    });
    let mut command = Command::default();
    let report = allocator.allocate(model, &kin, &AllocationRequest::wrench(w), &mut command)?;
    let k = model.kinematics(&q, &command.phi, &command.theta)?;
    let up = w.fixed_rows::<3>(0).into_owned();
    Ok((
        f_min_fixed_phi_with_up(&k, &up)?,
        tau_min_fixed_phi(&k),
        command.phi,
        report.roll_offset,
        f_min_code(&k, &up),
    ))
}

/// f'_min as the paper-era code computes it (eq. 79 literally: normalised thrust projection).
fn f_min_code(kin: &Kinematics<4>, up: &Vector3<f64>) -> f64 {
    f_min_fixed_phi_thrust_projection(kin, up).unwrap_or(f64::NAN)
}

fn wrap(a: f64) -> f64 {
    let t = 2.0 * std::f64::consts::PI;
    let x = (a + std::f64::consts::PI).rem_euclid(t) - std::f64::consts::PI;
    if x <= -std::f64::consts::PI {
        x + t
    } else {
        x
    }
}

/// Stage 1 of Fig. 7 (φ_des, no avoidance) on the public stage-1 solver, and ν_i (the roll
/// that makes rotor i vertical, eq. 84–86).
fn stage1(model: &RobotModel<4>) -> Res<(Kinematics<4>, [f64; 4])> {
    let q = JointAngles::from_slice(&NORMAL_FORM)?;
    let kin0 = model.kinematics(&q, &[0.0; 4], &[0.0; 4])?;
    let w = hover(model);
    let up = w.fixed_rows::<3>(0).into_owned();
    let mut kin: Kinematics<4> = kin0;
    let mut forces = [Vector3::zeros(); 4];
    solve_min_norm(
        model.params(),
        &mut kin,
        &w,
        &Vector3::zeros(),
        &kin0.cog_in_root,
        &[Vector3::zeros(); 4],
        &[RotorFreedom::Free; 4],
        &AllocatorConfig::default().solve,
        &mut forces,
    )?;
    let mut nu = [0.0; 4];
    for (i, n) in nu.iter_mut().enumerate() {
        let d = kin.link_rotations[i].transpose() * up;
        *n = (-d.y).atan2(d.z);
    }
    Ok((kin, nu))
}

/// Eq. 87–89 generalised: the rolls of the rotors in `fixes` (0-based index, signed offset
/// from φ_des \[rad\]) fixed, the others re-allocated by the public stage-1 solver.
fn avoid_fixed(model: &RobotModel<4>, fixes: &[(usize, f64)]) -> Res<(f64, f64, [f64; 4], f64)> {
    let params = model.params();
    let (mut kin, _) = stage1(model)?;
    let w = hover(model);
    let up = w.fixed_rows::<3>(0).into_owned();
    let cog = model
        .kinematics(
            &JointAngles::from_slice(&NORMAL_FORM)?,
            &[0.0; 4],
            &[0.0; 4],
        )?
        .cog_in_root;
    let mut phi = kin.phi;
    let mut freedom = [RotorFreedom::Free; 4];
    for &(i, offset) in fixes {
        phi[i] += offset;
        freedom[i] = RotorFreedom::FixedRoll(phi[i]);
    }
    let theta = kin.theta;
    kin.update_gimbals(params, &phi, &theta)?;
    let mut forces = [Vector3::zeros(); 4];
    solve_min_norm(
        params,
        &mut kin,
        &w,
        &Vector3::zeros(),
        &cog,
        &[Vector3::zeros(); 4],
        &freedom,
        &AllocatorConfig::default().solve,
        &mut forces,
    )?;
    Ok((
        f_min_fixed_phi_with_up(&kin, &up)?,
        tau_min_fixed_phi(&kin),
        kin.phi,
        f_min_code(&kin, &up),
    ))
}

fn scaled_mass(k: f64) -> RobotParams<4> {
    let mut p = DRAGON_QUAD;
    for l in p.links.iter_mut() {
        l.body.mass *= k;
        l.gimbal.roll_module.mass *= k;
        l.gimbal.pitch_module.mass *= k;
        l.gimbal.rotor_mass *= k;
        l.joint.inter_joint.mass *= k;
        for row in l.body.inertia.iter_mut() {
            for v in row.iter_mut() {
                *v *= k;
            }
        }
    }
    p
}

fn main() -> Res<()> {
    let model = RobotModel::new(DRAGON_QUAD)?;
    let off = AllocatorConfig {
        singularity_avoidance: false,
        ..AllocatorConfig::default()
    };
    let (f0, t0, phi0, _, fc0) = allocate(&model, off)?;
    let (f1, t1, phi1, o1, fc1) = allocate(&model, AllocatorConfig::default())?;
    println!(
        "# Item 5: Fig. 7-8, normal form in the Fig. 6(c) attitude, m = {:.3} kg (paper 7.6 kg)",
        model.total_mass()
    );
    println!();
    println!("| quantity | paper before | paper after | ours before | ours after |");
    println!("|---|---|---|---|---|");
    println!("| f'_min (eq. 77) | 0.41 | 0.31 | {f0:.3} | {f1:.3} |");
    println!("| tau'_min (eq. 78) [m = N m/N] | 0.02 | 0.26 | {t0:.3} | {t1:.3} |");
    println!("| f'_min, paper-era code's u (normalised thrust projection) | 0.41 | 0.31 | {fc0:.3} | {fc1:.3} |");
    println!(
        "| phi [rad] | - | - | {:.3?} | {:.3?} (pivot rotor 2, offset {o1:+.3}) |",
        phi0, phi1
    );

    for d in [1.0, -1.0] {
        let (f, t, _, fc) = avoid_fixed(&model, &[(1, -d * 0.5), (2, d * 0.5)])?;
        println!(
            "| after, paper-era code (rotors 2 and 3 fixed, opposite offsets 0.5, direction {d:+}) | - | f'_min {f:.3}, code's f'_min {fc:.3} | - | tau'_min {t:.3} |"
        );
    }
    println!();
    println!("# Delta phi on the allocator's pivot (rotor 2 = N_r/2, 1-based), one attempt, always applied");
    println!();
    println!("| Delta phi [rad] | f'_min | tau'_min |");
    println!("|---|---|---|");
    for dphi in [0.1, 0.2, 0.349, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0, 1.2, 1.5] {
        let (f, t, _, _, _) = allocate(
            &model,
            AllocatorConfig {
                roll_offset: dphi,
                roll_offset_attempts: 1,
                tau_min_threshold: 1e3,
                ..AllocatorConfig::default()
            },
        )?;
        println!("| {dphi:.3} | {f:.3} | {t:.3} |");
    }

    println!();
    println!(
        "# pivot rotor(s) x Delta phi (eq. 86-89 re-implemented on the public stage-1 solver)"
    );
    println!();
    let (k1, nu) = stage1(&model)?;
    let sgn = |i: usize| {
        if wrap(k1.phi[i] - nu[i]) >= 0.0 {
            1.0
        } else {
            -1.0
        }
    };
    println!("stage-1 phi_des {:.4?}, nu {:.4?}", k1.phi, nu);
    println!();
    println!(
        "| pivot (1-based) | Delta phi [rad] | f'_min | f'_min (code's u) | tau'_min | phi [rad] |"
    );
    println!("|---|---|---|---|---|---|");
    for pivot in 0..4 {
        for dphi in [0.349, 0.5, 1.0] {
            let (f, t, phi, fc) = avoid_fixed(&model, &[(pivot, sgn(pivot) * dphi)])?;
            println!(
                "| {} (eq. 86) | {dphi:.3} | {f:.3} | {fc:.3} | {t:.3} | {phi:.3?} |",
                pivot + 1
            );
        }
    }
    // The paper-era code (FullVectoringControl, `pivot_gimbals_for_fctmin`): rotors 2 and 3
    // both fixed, offsets of opposite sign, Δφ = 0.5; the sign follows the last change of φ_2.
    for dphi in [0.349, 0.5, 1.0] {
        for d in [1.0, -1.0] {
            let (f, t, phi, fc) = avoid_fixed(&model, &[(1, -d * dphi), (2, d * dphi)])?;
            println!(
                "| 2 and 3, opposite (paper-era code), direction {d:+} | {dphi:.3} | {f:.3} | {fc:.3} | {t:.3} | {phi:.3?} |"
            );
        }
    }

    println!();
    println!("# mass: 7.355 kg (ours) vs 7.6 kg (paper)");
    println!();
    println!(
        "| model | m [kg] | f'_min before | tau'_min before | f'_min after | tau'_min after |"
    );
    println!("|---|---|---|---|---|---|");
    let variants: Vec<(&str, RobotParams<4>)> = {
        let mut v = vec![
            ("ours", DRAGON_QUAD),
            (
                "all masses x 7.6/7.355",
                scaled_mass(7.6 / DRAGON_QUAD.total_mass()),
            ),
        ];
        for (i, name) in [
            "+0.245 kg on link 1",
            "+0.245 kg on link 2",
            "+0.245 kg on link 3",
            "+0.245 kg on link 4",
        ]
        .iter()
        .enumerate()
        {
            let mut p = DRAGON_QUAD;
            p.links[i].body.mass += 7.6 - DRAGON_QUAD.total_mass();
            v.push((name, p));
        }
        v
    };
    for (name, p) in variants {
        let m = RobotModel::new(p)?;
        let (fb, tb, _, _, _) = allocate(&m, off)?;
        let (fa, ta, _, _, _) = allocate(&m, AllocatorConfig::default())?;
        println!(
            "| {name} | {:.3} | {fb:.3} | {tb:.4} | {fa:.3} | {ta:.4} |",
            m.total_mass()
        );
    }

    // The limit of Fig. 7: every rotor exactly vertical (φ_i = ν_i, θ_i = 0).
    let q = JointAngles::from_slice(&NORMAL_FORM)?;
    let kin = model.kinematics(&q, &[0.0; 4], &[0.0; 4])?;
    let up = hover(&model).fixed_rows::<3>(0).into_owned();
    let mut nu = [0.0; 4];
    for (i, n) in nu.iter_mut().enumerate() {
        let d = kin.link_rotations[i].transpose() * up;
        *n = (-d.y).atan2(d.z);
    }
    let kv = model.kinematics(&q, &nu, &[0.0; 4])?;
    println!();
    println!(
        "all rotors vertical (phi = nu = {:.3?}): f'_min {:.3}, tau'_min {:.4}",
        nu,
        f_min_fixed_phi_with_up(&kv, &up)?,
        tau_min_fixed_phi(&kv)
    );
    Ok(())
}
