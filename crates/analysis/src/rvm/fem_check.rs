//! Second, independent method for the modal beam: a Hermite-cubic finite-element model of the
//! clamped–free bar with the modules as nodal point masses and rotary inertias (consistent mass
//! matrix), solved as a dense generalised eigenproblem. It must agree with the core's exact
//! segment-wise solution on the first four frequencies to 0.1 % and on the mass-normalised
//! mode shapes at the modules.

use aerolink_core::beam::{BarParams, ModalBeam, RvmModule};
use nalgebra::{DMatrix, SymmetricEigen};

/// Frequencies ω [rad/s] (ascending) and mass-normalised eigenvectors of the FEM model.
fn fem_modes(bar: &BarParams, modules: &[RvmModule], elements: usize) -> (Vec<f64>, DMatrix<f64>) {
    let h = bar.length / elements as f64;
    let n = 2 * elements; // nodes 1..=elements, (w, θ) each; node 0 clamped
    let mut k = DMatrix::<f64>::zeros(n, n);
    let mut m = DMatrix::<f64>::zeros(n, n);
    let ei = bar.flexural_rigidity() / (h * h * h);
    let ke = [
        [12.0, 6.0 * h, -12.0, 6.0 * h],
        [6.0 * h, 4.0 * h * h, -6.0 * h, 2.0 * h * h],
        [-12.0, -6.0 * h, 12.0, -6.0 * h],
        [6.0 * h, 2.0 * h * h, -6.0 * h, 4.0 * h * h],
    ];
    let ma = bar.mass_per_length() * h / 420.0;
    let me = [
        [156.0, 22.0 * h, 54.0, -13.0 * h],
        [22.0 * h, 4.0 * h * h, 13.0 * h, -3.0 * h * h],
        [54.0, 13.0 * h, 156.0, -22.0 * h],
        [-13.0 * h, -3.0 * h * h, -22.0 * h, 4.0 * h * h],
    ];
    for e in 0..elements {
        // Global DOF of local DOF a: node e → 2(e−1) + a, node e+1 → 2e + a − 2.
        let dof = |a: usize| -> Option<usize> {
            let node = e + a / 2;
            if node == 0 {
                None
            } else {
                Some(2 * (node - 1) + a % 2)
            }
        };
        for a in 0..4 {
            for b in 0..4 {
                if let (Some(i), Some(j)) = (dof(a), dof(b)) {
                    k[(i, j)] += ei * ke[a][b];
                    m[(i, j)] += ma * me[a][b];
                }
            }
        }
    }
    for module in modules {
        let node = (module.position / h).round() as usize;
        assert!(
            (node as f64 * h - module.position).abs() < 1e-9,
            "module off the mesh"
        );
        m[(2 * (node - 1), 2 * (node - 1))] += module.mass;
        m[(2 * node - 1, 2 * node - 1)] += module.inertia;
    }
    let l = m.clone().cholesky().unwrap().l();
    let l_inv = l.clone().try_inverse().unwrap();
    let c = &l_inv * &k * l_inv.transpose();
    let c = (&c + c.transpose()) * 0.5;
    let eig = SymmetricEigen::new(c);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|a, b| eig.eigenvalues[*a].total_cmp(&eig.eigenvalues[*b]));
    let omega: Vec<f64> = order.iter().map(|i| eig.eigenvalues[*i].sqrt()).collect();
    // Back to physical DOFs: v = L⁻ᵀ y is M-orthonormal.
    let vectors = l_inv.transpose() * &eig.eigenvectors;
    let sorted = DMatrix::from_fn(n, n, |r, c| vectors[(r, order[c])]);
    (omega, sorted)
}

#[test]
fn hermite_fem_agrees_with_the_exact_modal_beam() {
    let bar = BarParams::rvm_paper();
    let modules = [
        RvmModule::new(1.2, 0.4, 3e-3),
        RvmModule::new(1.9, 0.25, 2e-3),
    ];
    let beam = ModalBeam::<4, 2>::new(bar, modules).unwrap();
    let elements = 60; // h = 1/30 m: both modules sit on nodes (36 and 57)
    let (omega, vectors) = fem_modes(&bar, &modules, elements);
    let h = bar.length / elements as f64;
    for i in 0..4 {
        let rel = (omega[i] / beam.omega()[i] - 1.0).abs();
        println!("mode {}: FEM/exact − 1 = {rel:e}", i + 1);
        assert!(
            rel < 1e-3,
            "mode {}: FEM {} vs exact {}",
            i + 1,
            omega[i],
            beam.omega()[i]
        );
        // Mode shapes at the modules, after fixing the FEM sign by the tip (φ(l_f) > 0).
        let tip = vectors[(2 * (elements - 1), i)];
        let sign = tip.signum();
        for module in &modules {
            let node = (module.position / h).round() as usize;
            let fem = sign * vectors[(2 * (node - 1), i)];
            let exact = beam.values_at(module.position).unwrap().phi[i];
            assert!(
                (fem - exact).abs() < 2e-3 * (1.0 + exact.abs()),
                "φ_{}: {fem} vs {exact}",
                i + 1
            );
        }
    }
    // FEM frequencies are upper bounds (Rayleigh–Ritz with a consistent mass matrix).
    for (fem, exact) in omega.iter().zip(beam.omega().iter()) {
        assert!(*fem >= exact * (1.0 - 1e-12));
    }
}

#[test]
fn no_root_is_skipped_with_four_heavy_modules_and_eight_modes() {
    // Heavy masses and large rotary inertias crowd the spectrum; a skipped or doubled root would
    // shift every later frequency against the FEM model.
    let bar = BarParams::rvm_paper();
    let modules = [
        RvmModule::new(0.25, 1.0, 0.05),
        RvmModule::new(0.5, 0.05, 0.0),
        RvmModule::new(1.0, 0.8, 0.02),
        RvmModule::new(1.75, 0.3, 0.1),
    ];
    let beam = ModalBeam::<8, 4>::new(bar, modules).unwrap();
    let (omega, _) = fem_modes(&bar, &modules, 120);
    for (i, exact) in beam.omega().iter().enumerate() {
        let rel = (omega[i] / exact - 1.0).abs();
        println!("mode {}: FEM/exact − 1 = {rel:e}", i + 1);
        assert!(
            rel < 1e-3,
            "mode {}: FEM {} vs exact {exact}",
            i + 1,
            omega[i]
        );
    }
}
