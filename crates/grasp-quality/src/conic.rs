//! A thin crate-internal wrapper around clarabel: dense rows in, solution out.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use crate::error::QualityError;

/// `min ½ xᵀ diag(p_diag) x + qᵀx  s.t.  A x + s = b, s ∈ cones`, `A` given as dense rows.
pub(crate) struct ConicProblem {
    pub n: usize,
    pub p_diag: Vec<f64>,
    pub q: Vec<f64>,
    pub rows: Vec<Vec<f64>>,
    pub b: Vec<f64>,
    pub cones: Vec<SupportedConeT<f64>>,
}

/// The solver's answer.
pub(crate) struct ConicSolution {
    pub x: Vec<f64>,
    pub status: SolverStatus,
    pub iterations: u32,
}

impl ConicProblem {
    pub fn new(n: usize) -> Self {
        Self {
            n,
            p_diag: vec![0.0; n],
            q: vec![0.0; n],
            rows: Vec::new(),
            b: Vec::new(),
            cones: Vec::new(),
        }
    }

    /// Appends one constraint row `a · x + s = b`.
    pub fn row(&mut self, a: Vec<f64>, b: f64) {
        debug_assert_eq!(a.len(), self.n);
        self.rows.push(a);
        self.b.push(b);
    }

    pub fn solve(&self, tolerance: f64) -> Result<ConicSolution, QualityError> {
        self.solve_with(tolerance, 200)
    }

    /// As [`Self::solve`] with an explicit iteration cap.
    pub fn solve_with(&self, tolerance: f64, max_iter: u32) -> Result<ConicSolution, QualityError> {
        let m = self.rows.len();
        let mut colptr = vec![0usize];
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        for c in 0..self.n {
            for (r, row) in self.rows.iter().enumerate() {
                if row[c] != 0.0 {
                    rowval.push(r);
                    nzval.push(row[c]);
                }
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, self.n, colptr, rowval, nzval);
        let mut pcol = vec![0usize];
        let mut prow = Vec::new();
        let mut pval = Vec::new();
        for (c, &v) in self.p_diag.iter().enumerate() {
            if v != 0.0 {
                prow.push(c);
                pval.push(v);
            }
            pcol.push(prow.len());
        }
        let p = CscMatrix::new(self.n, self.n, pcol, prow, pval);
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(max_iter)
            .tol_gap_abs(tolerance)
            .tol_gap_rel(tolerance)
            .tol_feas(tolerance)
            .build()
            .map_err(|e| QualityError::Solver {
                status: format!("settings: {e:?}"),
            })?;
        let mut solver = DefaultSolver::new(&p, &self.q, &a, &self.b, &self.cones, settings)
            .map_err(|e| QualityError::Solver {
                status: format!("setup: {e:?}"),
            })?;
        solver.solve();
        let sol = &solver.solution;
        Ok(ConicSolution {
            x: sol.x.clone(),
            status: sol.status,
            iterations: sol.iterations,
        })
    }
}

/// Whether a status carries a usable primal solution.
pub(crate) fn solved(status: SolverStatus) -> bool {
    matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved)
}

/// Whether a status certifies primal infeasibility.
pub(crate) fn infeasible(status: SolverStatus) -> bool {
    matches!(
        status,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible
    )
}
