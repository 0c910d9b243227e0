//! `floatgrasp.Hand`: a hand loaded from URDF (hand-model), in the conventions of the
//! Python API — the configuration `q` is the vector of the **independent** joints
//! (`joint_names`; mimic joints follow their masters), poses are 4×4 homogeneous matrices
//! `T_palm_tip` in the palm link's frame (m), and a fingertip's geometric Jacobian is 6×n
//! (n = `len(q)`; rows linear velocity then angular velocity of the tip in the palm frame;
//! columns of joints that do not move the finger are zero).

use std::collections::HashMap;
use std::path::PathBuf;

use grasp_pipeline::grasp_core::Point3;
use grasp_pipeline::hand_model::{
    DEXMART_LIKE_URDF, FingertipKinematics, Hand, HandOptions, IkParams, IkWorkspace,
};
use nalgebra::Matrix6xX;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::to_py_err;

/// A multi-fingered hand (see the module docs for the conventions).
#[pyclass(name = "Hand", module = "floatgrasp._native", frozen)]
pub struct PyHand {
    hand: Hand,
}

impl PyHand {
    /// The full configuration of the independent joints `q`.
    fn full(&self, q: &[f64]) -> PyResult<Vec<f64>> {
        let mut full = vec![0.0; self.hand.dof()];
        self.hand.expand_actuated(q, &mut full).map_err(to_py_err)?;
        self.hand.check_configuration(&full).map_err(to_py_err)?;
        Ok(full)
    }

    fn finger_of(&self, finger: &Bound<'_, PyAny>) -> PyResult<usize> {
        if let Ok(name) = finger.extract::<String>() {
            return self.hand.finger_index(&name).ok_or_else(|| {
                let names: Vec<&str> = self
                    .hand
                    .fingers()
                    .iter()
                    .map(|f| f.name.as_str())
                    .collect();
                to_py_err(format!(
                    "no finger `{name}`: this hand has {}",
                    names.join(", ")
                ))
            });
        }
        let index: usize = finger.extract()?;
        self.hand.finger(index).map_err(to_py_err)?;
        Ok(index)
    }

    fn kinematics(&self, q: &[f64]) -> PyResult<FingertipKinematics> {
        let full = self.full(q)?;
        let mut kin = FingertipKinematics::new(&self.hand);
        self.hand
            .fingertip_kinematics(&full, &mut kin)
            .map_err(to_py_err)?;
        Ok(kin)
    }
}

fn options(
    package_dirs: Option<HashMap<String, PathBuf>>,
    palm: Option<String>,
    tips: Option<Vec<String>>,
) -> HandOptions {
    HandOptions {
        palm_link: palm,
        tip_links: tips,
        packages: package_dirs.unwrap_or_default(),
        base_dir: None,
    }
}

#[pymethods]
impl PyHand {
    /// Loads a hand from a URDF file; `package_dirs` maps `package://NAME` to folders,
    /// `palm` names the palm link (default: the root), `tips` the fingertip links (default:
    /// found automatically).
    #[staticmethod]
    #[pyo3(signature = (path, package_dirs=None, palm=None, tips=None))]
    fn from_urdf(
        py: Python<'_>,
        path: PathBuf,
        package_dirs: Option<HashMap<String, PathBuf>>,
        palm: Option<String>,
        tips: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let options = options(package_dirs, palm, tips);
        let hand = py
            .detach(|| Hand::from_urdf_file(&path, &options))
            .map_err(to_py_err)?;
        Ok(Self { hand })
    }

    /// The bundled DEXMART-like hand (five fingers), the default of `plan`.
    #[staticmethod]
    #[pyo3(signature = (palm=None, tips=None))]
    fn dexmart_like(palm: Option<String>, tips: Option<Vec<String>>) -> PyResult<Self> {
        let hand = Hand::from_urdf_str(DEXMART_LIKE_URDF, &options(None, palm, tips))
            .map_err(to_py_err)?;
        Ok(Self { hand })
    }

    /// The URDF's robot name.
    #[getter]
    fn name(&self) -> &str {
        self.hand.name()
    }

    /// The independent joints, in the order of `q`.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.hand
            .actuated_joints()
            .iter()
            .map(|&d| self.hand.dof_joint(d).name.clone())
            .collect()
    }

    /// The joint limits of `q`: `(lower, upper)` arrays (rad or m).
    #[getter]
    fn joint_limits<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let joints: Vec<_> = self
            .hand
            .actuated_joints()
            .iter()
            .map(|&d| self.hand.dof_joint(d).limits)
            .collect();
        let lower: Vec<f64> = joints.iter().map(|l| l.lower).collect();
        let upper: Vec<f64> = joints.iter().map(|l| l.upper).collect();
        (lower.into_pyarray(py), upper.into_pyarray(py))
    }

    /// The palm link's name: the frame of every pose and Jacobian.
    #[getter]
    fn palm_link(&self) -> String {
        self.hand.links()[self.hand.palm_link()].name.clone()
    }

    /// The fingers, in order: dicts with `name`, `tip_link`, `joints` (the chain's joint
    /// names, palm to tip, mimic joints included) and `q_indices` (the entries of `q` that
    /// move the finger).
    #[getter]
    fn fingers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for f in self.hand.fingers() {
            let d = PyDict::new(py);
            d.set_item("name", &f.name)?;
            d.set_item("tip_link", &self.hand.links()[f.tip_link].name)?;
            let joints: Vec<&str> = f
                .joints
                .iter()
                .map(|&j| self.hand.joints()[j].name.as_str())
                .collect();
            d.set_item("joints", joints)?;
            d.set_item("q_indices", f.actuated.clone())?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The middle of every joint's range (a `q`).
    fn mid_configuration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.hand
            .actuated_of(&self.hand.mid_configuration())
            .into_pyarray(py)
    }

    /// The fingertip poses `T_palm_tip` (4×4, m) at `q`, one per finger.
    fn fingertip_poses<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
    ) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        let kin = self.kinematics(&q)?;
        (0..self.hand.fingers().len())
            .map(|f| {
                let m = kin.tip_pose(f).to_homogeneous();
                let a = Array2::from_shape_fn((4, 4), |(r, c)| m[(r, c)]);
                Ok(a.into_pyarray(py))
            })
            .collect()
    }

    /// The fingertips' geometric Jacobians (6×n, n = `len(q)`) at `q`, one per finger.
    fn jacobians<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
    ) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        let kin = self.kinematics(&q)?;
        let n = q.len();
        let mut reduced = Matrix6xX::zeros(0);
        self.hand
            .fingers()
            .iter()
            .enumerate()
            .map(|(f, finger)| {
                kin.actuated_jacobian(finger, f, &mut reduced);
                let mut a = Array2::zeros((6, n));
                for (c, &column) in finger.actuated.iter().enumerate() {
                    for r in 0..6 {
                        a[[r, column]] = reduced[(r, c)];
                    }
                }
                Ok(a.into_pyarray(py))
            })
            .collect()
    }

    /// Moves finger `finger` (name or index) so that its tip reaches `target_position`
    /// (palm frame, m), from `q0`; returns `(q, converged)` (converged: the tip within
    /// `tolerance` of the target; otherwise `q` is the closest found).
    #[pyo3(signature = (finger, target_position, q0, *, tolerance=1e-7, max_iterations=200))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        finger: &Bound<'py, PyAny>,
        target_position: [f64; 3],
        q0: Vec<f64>,
        tolerance: f64,
        max_iterations: usize,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, bool)> {
        let f = self.finger_of(finger)?;
        let mut full = self.full(&q0)?;
        let params = IkParams {
            tolerance,
            max_iterations,
            ..IkParams::default()
        };
        let mut ws = IkWorkspace::new(&self.hand);
        let target = Point3::from(target_position);
        let info = self
            .hand
            .solve_fingertip_position(f, &target, &mut full, &params, &mut ws)
            .map_err(to_py_err)?;
        Ok((
            self.hand.actuated_of(&full).into_pyarray(py),
            info.converged,
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Hand(name={:?}, fingers={}, joints={})",
            self.hand.name(),
            self.hand.fingers().len(),
            self.hand.actuated_joints().len()
        )
    }
}

/// Adds the class to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyHand>()
}
