//! `aerolink.rvm`: rotor vibration-suppression modules on a flexible bar (RVM paper): the
//! Euler–Bernoulli modal model with the modules in the boundary conditions (Sec. III-A, eq.
//! 5–9), the modal state space (eq. 10), controllability (Theorem 1, eq. 11), the
//! controllability gramian and placement maps (Theorem 2, eq. 12–15, Fig. 4), gravity
//! feed-forward (Sec. IV-A), LQR (Sec. IV-D) and the module design (eq. 1–4).

use aerolink_analysis::rvm::bar_file::BarSpec;
use aerolink_analysis::rvm::design::{optimise_design, DesignOptions};
use aerolink_analysis::rvm::faer::Mat;
use aerolink_analysis::rvm::lyapunov::{gramian_exact, Coordinates};
use aerolink_analysis::rvm::model::{bare_modes, feedforward, modal_summary, ModalSummary};
use aerolink_analysis::rvm::placement::{place, GramianKind, Metric, PlacementOptions};
use aerolink_analysis::rvm::riccati::lqr;
use aerolink_analysis::rvm::RvmError;
use aerolink_core::beam::RvmModule;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use crate::arrays::{array1, array2_data, array2_rows, choice, real_array, scalar, shape_text};

/// `ValueError` for bad input, `RuntimeError` for a numerical failure, with the analysis
/// crate's message.
pub fn rvm_error(e: RvmError) -> PyErr {
    if e.bad_input() {
        PyValueError::new_err(e.to_string())
    } else {
        PyRuntimeError::new_err(e.to_string())
    }
}

/// A 2-D numpy array handed to Python.
type Matrix = Py<PyArray2<f64>>;

fn mat_array(py: Python<'_>, m: &Mat<f64>) -> Py<PyArray2<f64>> {
    let mut data = Vec::with_capacity(m.nrows() * m.ncols());
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            data.push(m[(i, j)]);
        }
    }
    array2_data(py, m.nrows(), m.ncols(), data)
}

/// A square or scalar weight as an `n × n` faer matrix (a scalar s means s·I).
fn weight(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Mat<f64>> {
    let a = real_array(obj, name)?;
    match a.shape.as_slice() {
        [] => Ok(Mat::<f64>::identity(n, n) * a.data.first().copied().unwrap_or(0.0)),
        [r, c] if *r == n && *c == n => Ok(Mat::from_fn(n, n, |i, j| {
            a.data.get(i * n + j).copied().unwrap_or(0.0)
        })),
        _ => Err(PyValueError::new_err(format!(
            "{name}: expected a scalar or shape ({n}, {n}), got {}",
            shape_text(&a.shape)
        ))),
    }
}

fn coordinates_of(name: &str) -> PyResult<Coordinates> {
    Ok(match choice(name, "coordinates", &["state", "energy"])? {
        "energy" => Coordinates::Energy,
        _ => Coordinates::State,
    })
}

/// A flexible bar with RVMs (a validated bar description, as `models/rvm_paper_bar.toml`).
#[pyclass(module = "aerolink.rvm", frozen)]
#[derive(Debug, Clone)]
pub struct Bar {
    spec: BarSpec,
}

/// Modal model of the bar with its modules (Sec. III-A, eq. 5–11).
#[pyclass(module = "aerolink.rvm", frozen, get_all)]
pub struct Modes {
    /// Natural frequencies ω_i [rad/s], shape (m,).
    pub omega: Py<PyArray1<f64>>,
    /// Natural frequencies ω_i / 2π \[Hz\], shape (m,).
    pub frequencies_hz: Py<PyArray1<f64>>,
    /// Dimensionless roots β_i l_f, shape (m,) (bare cantilever: 1.8751, 4.6941, 7.8548, …).
    pub beta_l: Py<PyArray1<f64>>,
    /// Damping ratios ζ_i, shape (m,).
    pub zeta: Py<PyArray1<f64>>,
    /// Mode shapes φ_i(l_j) at the modules, mass-normalised under eq. (5), shape (K, m).
    pub phi_at_modules: Py<PyArray2<f64>>,
    /// Slopes φ_i'(l_j) at the modules, shape (K, m).
    pub dphi_at_modules: Py<PyArray2<f64>>,
    /// φ_i(l_f) at the tip, shape (m,).
    pub phi_tip: Py<PyArray1<f64>>,
    /// Rank of the controllability matrix (eq. 11); `None` for a bar without modules.
    pub rank: Option<usize>,
    /// Number of states 2m.
    pub states: usize,
    /// Theorem 1: rank = 2m; `None` (not applicable) for a bar without modules.
    pub controllable: Option<bool>,
    /// Theorem 1 condition "placing" (no module set on a common node of a mode); `None`
    /// without modules.
    pub placing: Option<bool>,
    /// Theorem 1 condition "tilting" (cos θ_t,j ≠ 0 for every module); `None` without modules.
    pub tilting: Option<bool>,
    /// Theorem 1 condition "mode independency" (distinct frequencies); `None` without modules.
    pub mode_independency: Option<bool>,
}

/// LQR solution for ẋ = A x + B u, u = −K x (Sec. IV-D).
#[pyclass(module = "aerolink.rvm", frozen, get_all)]
pub struct Lqr {
    /// Gain K, shape (K, 2m).
    pub gain: Py<PyArray2<f64>>,
    /// Riccati solution P, shape (2m, 2m).
    pub p: Py<PyArray2<f64>>,
    /// Relative CARE residual.
    pub residual: f64,
    /// Eigenvalues of A − B K (complex), shape (2m,).
    pub closed_loop_eigenvalues: Py<PyAny>,
}

/// Gravity feed-forward of Sec. IV-A.
#[pyclass(module = "aerolink.rvm", frozen, get_all)]
pub struct Feedforward {
    /// Thrusts λ_m per module \[N\], shape (K,).
    pub thrusts: Py<PyArray1<f64>>,
    /// Equilibrium modal deflection δ_e, shape (m,).
    pub delta_e: Py<PyArray1<f64>>,
    /// Tip deflection without thrust \[m\] (linear modal model).
    pub tip_before: f64,
    /// Tip deflection with the feed-forward \[m\].
    pub tip_after: f64,
}

/// Optimal placement (grid search then pattern-search refinement).
#[pyclass(module = "aerolink.rvm", frozen, get_all)]
pub struct Placement {
    /// Refined optimal positions \[m\], shape (count,).
    pub positions: Py<PyArray1<f64>>,
    /// Metric at the refined optimum.
    pub value: f64,
    /// Best grid positions \[m\], shape (count,).
    pub grid_positions: Py<PyArray1<f64>>,
    /// Metric at the best grid point.
    pub grid_value: f64,
    /// Grid points evaluated.
    pub evaluated: usize,
    /// Grid points whose model failed.
    pub failed: usize,
}

/// An RVM design (eq. 1–4): rotor positions r_i and thrust directions u_i in the module frame.
#[pyclass(module = "aerolink.rvm", frozen, get_all)]
pub struct ModuleDesign {
    /// Rotor positions r_1, r_2 \[m\], shape (2, 3).
    pub r: Py<PyArray2<f64>>,
    /// Unit thrust directions u_1, u_2, shape (2, 3).
    pub u: Py<PyArray2<f64>>,
    /// Objective (u₁ × u₂) · e_y (eq. 1).
    pub objective: f64,
    /// Distance between the airflow axes \[m\].
    pub airflow_distance: f64,
    /// Largest constraint residual (eq. 2–4).
    pub max_residual: f64,
    /// Best objective of the dense feasibility sampling (a check of the optimiser).
    pub sampled_best: f64,
    /// Feasible samples found.
    pub sampled_feasible: usize,
    /// Starts that converged.
    pub starts_converged: usize,
}

fn modules_of(obj: &Bound<'_, PyAny>) -> PyResult<Vec<RvmModule>> {
    let a = real_array(obj, "modules")?;
    let (rows, cols) = match a.shape.as_slice() {
        [r, c] if (3..=4).contains(c) => (*r, *c),
        [c] if (3..=4).contains(c) => (1, *c),
        _ => {
            return Err(PyValueError::new_err(format!(
                "modules: expected rows (position [m], mass [kg], inertia [kg m²][, thrust angle \
                 [rad]]), shape (K, 3) or (K, 4), got {}",
                shape_text(&a.shape)
            )))
        }
    };
    if rows > 4 {
        return Err(PyValueError::new_err(format!(
            "modules: at most 4 modules, got {rows}"
        )));
    }
    Ok((0..rows)
        .map(|j| {
            let v = |k: usize| a.data.get(j * cols + k).copied().unwrap_or(0.0);
            RvmModule {
                position: v(0),
                mass: v(1),
                inertia: v(2),
                thrust_angle: if cols == 4 { v(3) } else { 0.0 },
            }
        })
        .collect())
}

impl Bar {
    fn model(&self) -> PyResult<ModalSummary> {
        if self.spec.modules.is_empty() {
            return Err(PyValueError::new_err(
                "the bar has no modules: pass modules=[[x, m, I], …]",
            ));
        }
        modal_summary(&self.spec, &self.spec.modules).map_err(rvm_error)
    }

    fn with_modes(&self, modes: Option<usize>) -> PyResult<Bar> {
        let mut spec = self.spec.clone();
        if let Some(m) = modes {
            if !(1..=8).contains(&m) {
                return Err(PyValueError::new_err(format!(
                    "modes: must be 1..=8, got {m}"
                )));
            }
            spec.modes = m;
        }
        Ok(Bar { spec })
    }
}

#[pymethods]
impl Bar {
    /// A bar of rectangular section (bending across `thickness`) clamped at x = 0, with
    /// `modules` as rows (position \[m\], mass \[kg\], rotary inertia [kg m²][, thrust angle
    /// \[rad\]]). Damping: `damping_ratio` ζ for every mode, or Rayleigh `rayleigh_alpha` [1/s]
    /// and `rayleigh_beta` \[s\] (default α = 0.05, β = 0 as the built-in bar). Defaults: the
    /// paper's 2 m aluminium bar (Sec. V).
    #[new]
    #[pyo3(signature = (length=2.0, youngs_modulus=70e9, density=2700.0, width=0.040, thickness=0.003, *, modes=2, damping_ratio=None, rayleigh_alpha=None, rayleigh_beta=None, max_position=None, modules=None))]
    #[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
    fn new(
        length: f64,
        youngs_modulus: f64,
        density: f64,
        width: f64,
        thickness: f64,
        modes: i64,
        damping_ratio: Option<f64>,
        rayleigh_alpha: Option<f64>,
        rayleigh_beta: Option<f64>,
        max_position: Option<f64>,
        modules: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        for (name, v) in [
            ("length", length),
            ("youngs_modulus", youngs_modulus),
            ("density", density),
            ("width", width),
            ("thickness", thickness),
        ] {
            scalar(v, name)?;
        }
        let mut text = format!(
            "[bar]\nlength = {length:?}\nyoungs_modulus = {youngs_modulus:?}\ndensity = {density:?}\n\
             width = {width:?}\nthickness = {thickness:?}\nmodes = {modes}\n"
        );
        match (damping_ratio, rayleigh_alpha, rayleigh_beta) {
            (Some(z), None, None) => {
                text += &format!("damping_ratio = {:?}\n", scalar(z, "damping_ratio")?)
            }
            (None, a, b) => {
                text += &format!(
                    "rayleigh_alpha = {:?}\nrayleigh_beta = {:?}\n",
                    scalar(a.unwrap_or(0.05), "rayleigh_alpha")?,
                    scalar(b.unwrap_or(0.0), "rayleigh_beta")?
                )
            }
            _ => {
                return Err(PyValueError::new_err(
                    "damping: give damping_ratio or rayleigh_alpha/rayleigh_beta, not both",
                ))
            }
        }
        if let Some(x) = max_position {
            text += &format!("max_position = {:?}\n", scalar(x, "max_position")?);
        }
        let mut spec = BarSpec::from_toml_str(&text, "Bar(...)").map_err(rvm_error)?;
        if let Some(m) = modules {
            if !m.is_none() {
                spec.modules = modules_of(m)?;
                for (j, module) in spec.modules.iter().enumerate() {
                    module
                        .validate(j, spec.bar.length)
                        .map_err(|e| PyValueError::new_err(format!("modules: row {j}: {e}")))?;
                }
            }
        }
        Ok(Self { spec })
    }

    /// The built-in bar (`models/rvm_paper_bar.toml`): the paper's 2 m bar with two modules
    /// (0.6 kg, 4.9e-3 kg m², assumed) at 1.15 m and 1.95 m, 2 modes, D = 0.05 I.
    #[staticmethod]
    fn paper_default() -> PyResult<Self> {
        Ok(Self {
            spec: BarSpec::paper_default().map_err(rvm_error)?,
        })
    }

    /// A bar from a description file (TOML).
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        Ok(Self {
            spec: BarSpec::from_file(&path).map_err(rvm_error)?,
        })
    }

    /// The same bar with the modules replaced (rows: position, mass, inertia[, angle]).
    fn with_modules(&self, modules: &Bound<'_, PyAny>) -> PyResult<Self> {
        let mut spec = self.spec.clone();
        spec.modules = modules_of(modules)?;
        for (j, module) in spec.modules.iter().enumerate() {
            module
                .validate(j, spec.bar.length)
                .map_err(|e| PyValueError::new_err(format!("modules: row {j}: {e}")))?;
        }
        Ok(Self { spec })
    }

    /// Length l_f \[m\].
    #[getter]
    fn length(&self) -> f64 {
        self.spec.bar.length
    }

    /// Flexural rigidity E I [N m²].
    #[getter]
    fn flexural_rigidity(&self) -> f64 {
        self.spec.bar.youngs_modulus * self.spec.bar.second_moment
    }

    /// Mass per length ρ A [kg/m].
    #[getter]
    fn mass_per_length(&self) -> f64 {
        self.spec.bar.density * self.spec.bar.area
    }

    /// Number of modes m of the model.
    #[getter]
    fn mode_count(&self) -> usize {
        self.spec.modes
    }

    /// Upper end of the admissible module range \[m\].
    #[getter]
    fn max_position(&self) -> f64 {
        self.spec.max_position
    }

    /// The modules as rows (position, mass, inertia, thrust angle), shape (K, 4).
    #[getter]
    fn modules(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        let rows: Vec<[f64; 4]> = self
            .spec
            .modules
            .iter()
            .map(|m| [m.position, m.mass, m.inertia, m.thrust_angle])
            .collect();
        array2_rows(py, &rows, 4)
    }

    /// Natural frequencies, mode shapes at the modules and Theorem 1 for `n` modes (default
    /// the bar's): the exact Euler–Bernoulli solution with the modules in the jump conditions.
    /// A bar without modules gives the bare cantilever's modes (β_n l_f = 1.8751, 4.6941, …)
    /// with shapes at the modules of shape (0, m) and the controllability entries `None`.
    #[pyo3(signature = (n=None))]
    fn modes(&self, py: Python<'_>, n: Option<usize>) -> PyResult<Modes> {
        let bar = self.with_modes(n)?;
        if bar.spec.modules.is_empty() {
            let bare = bare_modes(&bar.spec).map_err(rvm_error)?;
            let m = bare.omega.len();
            let empty: Vec<Vec<f64>> = Vec::new();
            return Ok(Modes {
                omega: array1(py, &bare.omega),
                frequencies_hz: array1(py, &bare.frequencies_hz()),
                beta_l: array1(py, &bare.lambda),
                zeta: array1(py, &bare.zeta),
                phi_at_modules: array2_rows(py, &empty, m),
                dphi_at_modules: array2_rows(py, &empty, m),
                phi_tip: array1(py, &bare.phi_tip),
                rank: None,
                states: 2 * m,
                controllable: None,
                placing: None,
                tilting: None,
                mode_independency: None,
            });
        }
        let model = bar.model()?;
        let m = model.modes();
        let c = model.conditions;
        Ok(Modes {
            omega: array1(py, &model.omega),
            frequencies_hz: array1(py, &model.frequencies_hz()),
            beta_l: array1(py, &model.lambda),
            zeta: array1(py, &model.zeta),
            phi_at_modules: array2_rows(py, &model.phi_at_modules, m),
            dphi_at_modules: array2_rows(py, &model.dphi_at_modules, m),
            phi_tip: array1(py, &model.phi_tip),
            rank: Some(model.rank),
            states: 2 * m,
            controllable: Some(model.controllable()),
            placing: Some(c.placing),
            tilting: Some(c.tilting),
            mode_independency: Some(c.mode_independency),
        })
    }

    /// The modal state space ẋ = A x + B u (eq. 10) with x = [δ̇; δ] (`"state"`) or the
    /// energy-scaled z = [δ̇; Ω δ] (`"energy"`, Theorem 2's coordinates): (A (2m, 2m), B (2m, K)).
    #[pyo3(signature = (coordinates="state", modes=None))]
    fn state_space(
        &self,
        py: Python<'_>,
        coordinates: &str,
        modes: Option<usize>,
    ) -> PyResult<(Matrix, Matrix)> {
        let model = self.with_modes(modes)?.model()?;
        let a = match coordinates_of(coordinates)? {
            Coordinates::State => &model.a_state,
            Coordinates::Energy => &model.a_energy,
        };
        Ok((mat_array(py, a), mat_array(py, &model.b)))
    }

    /// Controllability gramian W_c solving A W + W Aᵀ + B Bᵀ = 0 (eq. 12–13), `kind` =
    /// `"exact"` (Lyapunov solve) or `"theorem2"` (the diagonal approximation of eq. 15), in
    /// `coordinates` `"state"` or `"energy"`. Needs damping in every mode. Shape (2m, 2m).
    #[pyo3(signature = (coordinates="state", kind="exact", modes=None))]
    fn gramian(
        &self,
        py: Python<'_>,
        coordinates: &str,
        kind: &str,
        modes: Option<usize>,
    ) -> PyResult<Py<PyArray2<f64>>> {
        let coordinates = coordinates_of(coordinates)?;
        let kind = choice(kind, "kind", &["exact", "theorem2"])?;
        let model = self.with_modes(modes)?.model()?;
        if kind == "theorem2" {
            let t2 = model.theorem2.as_ref().ok_or_else(|| {
                PyValueError::new_err("gramian: Theorem 2 needs damping > 0 in every mode")
            })?;
            let d = match coordinates {
                Coordinates::State => &t2.state,
                Coordinates::Energy => &t2.energy,
            };
            let n = d.len();
            let w = Mat::from_fn(n, n, |i, j| {
                if i == j {
                    d.get(i).copied().unwrap_or(0.0)
                } else {
                    0.0
                }
            });
            return Ok(mat_array(py, &w));
        }
        let w = gramian_exact(&model, coordinates).map_err(rvm_error)?;
        Ok(mat_array(py, &w))
    }

    /// Grid positions l = step, 2·step, … ≤ max_position \[m\] of the placement map's axes.
    #[pyo3(signature = (step=0.005, max_position=None))]
    fn placement_grid(
        &self,
        py: Python<'_>,
        step: f64,
        max_position: Option<f64>,
    ) -> PyResult<Py<PyArray1<f64>>> {
        let max = self.range(max_position)?;
        let step = positive_step(step)?;
        let n = (max / step + 1e-9).floor() as usize;
        let v: Vec<f64> = (1..=n).map(|g| g as f64 * step).collect();
        Ok(array1(py, &v))
    }

    /// Placement map of Fig. 4: the metric (`"det"` or `"trace"` of W_c) for two modules at
    /// every pair of grid positions (see `placement_grid`), as a symmetric 2-D array
    /// `map[i, j]` for l₁ = grid[i], l₂ = grid[j] (NaN on the diagonal and where the model
    /// failed). The modules take mass, inertia and angle from the bar's modules. Threads: 0 =
    /// all cores. The GIL is released during the computation.
    #[pyo3(signature = (count=2, metric="det", step=0.005, *, gramian="exact", coordinates="state", max_position=None, threads=0))]
    #[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
    fn placement_map(
        &self,
        py: Python<'_>,
        count: usize,
        metric: &str,
        step: f64,
        gramian: &str,
        coordinates: &str,
        max_position: Option<f64>,
        threads: usize,
    ) -> PyResult<Py<PyArray2<f64>>> {
        if count != 2 {
            return Err(PyValueError::new_err(format!(
                "placement_map: a 2-D map needs count=2, got {count}; use Bar.place for 1, 3 or 4 modules"
            )));
        }
        let metric = choice(metric, "metric", &["det", "trace"])?;
        let (spec, options) = self.placement_setup(
            count,
            step,
            gramian,
            coordinates,
            max_position,
            threads,
            true,
        )?;
        let result = py.detach(|| place(&spec, &options)).map_err(rvm_error)?;
        let n = (spec.max_position / options.step + 1e-9).floor() as usize;
        let mut map = vec![f64::NAN; n * n];
        for p in &result.map {
            let (Some(a), Some(b)) = (p.positions.first(), p.positions.get(1)) else {
                continue;
            };
            let i = (a / options.step).round() as usize;
            let j = (b / options.step).round() as usize;
            if i == 0 || j == 0 || i > n || j > n {
                continue;
            }
            let v = if metric == "det" { p.det } else { p.trace };
            if let Some(x) = map.get_mut((i - 1) * n + (j - 1)) {
                *x = v;
            }
            if let Some(x) = map.get_mut((j - 1) * n + (i - 1)) {
                *x = v;
            }
        }
        Ok(array2_data(py, n, n, map))
    }

    /// Optimal placement of `count` (1..=4) modules maximising `metric` (`"det"` or
    /// `"trace"`): grid search then pattern-search refinement (Theorem 2, Fig. 4).
    #[pyo3(signature = (count=2, metric="det", step=0.005, *, gramian="exact", coordinates="state", max_position=None, threads=0))]
    #[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
    fn place(
        &self,
        py: Python<'_>,
        count: usize,
        metric: &str,
        step: f64,
        gramian: &str,
        coordinates: &str,
        max_position: Option<f64>,
        threads: usize,
    ) -> PyResult<Placement> {
        let metric = match choice(metric, "metric", &["det", "trace"])? {
            "trace" => Metric::Trace,
            _ => Metric::Det,
        };
        let (spec, options) = self.placement_setup(
            count,
            step,
            gramian,
            coordinates,
            max_position,
            threads,
            false,
        )?;
        let result = py.detach(|| place(&spec, &options)).map_err(rvm_error)?;
        let best = result.optimum(metric);
        Ok(Placement {
            positions: array1(py, &best.positions),
            value: best.value,
            grid_positions: array1(py, &best.grid_positions),
            grid_value: best.grid_value,
            evaluated: result.evaluated,
            failed: result.failed,
        })
    }

    /// LQR for the modal dynamics in the state [δ̇; δ] (Sec. IV-D): minimises ∫ xᵀQx + uᵀRu,
    /// u = −K x. `q`, `r`: scalars (times I) or matrices (2m, 2m) and (K, K); defaults 1 and
    /// 0.1 (as `aerolink rvm lqr`). Matrix sign function + Newton–Kleinman, residual checked.
    #[pyo3(signature = (q=None, r=None))]
    fn lqr(
        &self,
        py: Python<'_>,
        q: Option<&Bound<'_, PyAny>>,
        r: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Lqr> {
        let model = self.model()?;
        let n = model.a_state.nrows();
        let k = model.b.ncols();
        let q = match q {
            Some(o) if !o.is_none() => weight(o, "q", n)?,
            _ => Mat::<f64>::identity(n, n),
        };
        let r = match r {
            Some(o) if !o.is_none() => weight(o, "r", k)?,
            _ => Mat::<f64>::identity(k, k) * 0.1,
        };
        let sol = lqr(
            model.a_state.as_ref(),
            model.b.as_ref(),
            q.as_ref(),
            r.as_ref(),
        )
        .map_err(rvm_error)?;
        let eig: Vec<numpy::Complex64> = sol
            .closed_loop_eigenvalues
            .iter()
            .map(|(re, im)| numpy::Complex64::new(*re, *im))
            .collect();
        let eig = numpy::PyArray1::from_vec(py, eig).into_any().unbind();
        Ok(Lqr {
            gain: mat_array(py, &sol.gain),
            p: mat_array(py, &sol.p),
            residual: sol.residual,
            closed_loop_eigenvalues: eig,
        })
    }

    /// Gravity feed-forward (Sec. IV-A): module thrusts that cancel the static deflection of
    /// the bar at `angle` above the horizontal \[rad\], gravity [m/s²].
    #[pyo3(signature = (angle=0.0, gravity=aerolink_core::beam::feedforward::STANDARD_GRAVITY))]
    fn feedforward(&self, py: Python<'_>, angle: f64, gravity: f64) -> PyResult<Feedforward> {
        if self.spec.modules.is_empty() {
            return Err(PyValueError::new_err("feedforward: the bar has no modules"));
        }
        let ff = feedforward(
            &self.spec,
            &self.spec.modules,
            scalar(angle, "angle")?,
            scalar(gravity, "gravity")?,
        )
        .map_err(rvm_error)?;
        Ok(Feedforward {
            thrusts: array1(py, &ff.thrusts),
            delta_e: array1(py, &ff.delta_e),
            tip_before: ff.tip_before,
            tip_after: ff.tip_after,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Bar(length={} m, EI={:.4} N m², modes={}, modules={})",
            self.spec.bar.length,
            self.flexural_rigidity(),
            self.spec.modes,
            self.spec.modules.len()
        )
    }
}

fn positive_step(step: f64) -> PyResult<f64> {
    if step.is_finite() && step > 0.0 {
        Ok(step)
    } else {
        Err(PyValueError::new_err(format!(
            "step: grid step must be a finite number > 0, got {step}"
        )))
    }
}

impl Bar {
    fn range(&self, max_position: Option<f64>) -> PyResult<f64> {
        match max_position {
            None => Ok(self.spec.max_position),
            Some(x) if x.is_finite() && x > 0.0 && x <= self.spec.bar.length => Ok(x),
            Some(x) => Err(PyValueError::new_err(format!(
                "max_position: must be in (0, {}], got {x}",
                self.spec.bar.length
            ))),
        }
    }

    #[allow(clippy::too_many_arguments)] // reason: Python keyword arguments
    fn placement_setup(
        &self,
        count: usize,
        step: f64,
        gramian: &str,
        coordinates: &str,
        max_position: Option<f64>,
        threads: usize,
        keep_map: bool,
    ) -> PyResult<(BarSpec, PlacementOptions)> {
        let mut spec = self.spec.clone();
        spec.max_position = self.range(max_position)?;
        let options = PlacementOptions {
            count,
            step: positive_step(step)?,
            gramian: match choice(gramian, "gramian", &["exact", "theorem2"])? {
                "theorem2" => GramianKind::Theorem2,
                _ => GramianKind::Exact,
            },
            coordinates: coordinates_of(coordinates)?,
            threads,
            keep_map,
            ..PlacementOptions::default()
        };
        Ok((spec, options))
    }
}

/// Module design optimisation, eq. (1)–(4): rotor positions r_i and directions u_i maximising
/// (u₁ × u₂)·e_y under the torsion and weight balance, |r_i| ≤ r_max and the airflow distance
/// d_aero. γ and d_aero are assumptions (the paper gives none).
#[pyfunction]
#[pyo3(signature = (r_max=0.15, gamma=0.016, d_aero=0.13, *, starts=24, check_samples=10, seed=None))]
fn design_module(
    py: Python<'_>,
    r_max: f64,
    gamma: f64,
    d_aero: f64,
    starts: usize,
    check_samples: usize,
    seed: Option<u64>,
) -> PyResult<ModuleDesign> {
    let defaults = DesignOptions::default();
    let options = DesignOptions {
        r_max: scalar(r_max, "r_max")?,
        gamma: scalar(gamma, "gamma")?,
        d_aero: scalar(d_aero, "d_aero")?,
        starts,
        check_samples,
        seed: seed.unwrap_or(defaults.seed),
        ..defaults
    };
    let d = py.detach(|| optimise_design(&options)).map_err(rvm_error)?;
    Ok(ModuleDesign {
        r: array2_rows(py, &d.r, 3),
        u: array2_rows(py, &d.u, 3),
        objective: d.objective,
        airflow_distance: d.airflow_distance,
        max_residual: d.residuals.max(),
        sampled_best: d.sampled_best,
        sampled_feasible: d.sampled_feasible,
        starts_converged: d.starts_converged,
    })
}

/// Adds the rvm classes and functions to the native module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Bar>()?;
    m.add_class::<Modes>()?;
    m.add_class::<Lqr>()?;
    m.add_class::<Feedforward>()?;
    m.add_class::<Placement>()?;
    m.add_class::<ModuleDesign>()?;
    m.add_function(wrap_pyfunction!(design_module, m)?)?;
    Ok(())
}
