//! Derivative chains: which column is the time derivative of which.
//!
//! The flattener gives columns for `x`, `der(x)`, possibly `der(der(x))`, …; this module checks
//! the map once (every column differentiated at most once, no cycles) so the algorithms can walk
//! chains without guarding against malformed input.

use super::{StructureError, VarIdx};

/// Validated derivative structure of the columns of a graph.
///
/// `derivative_of(v) = Some(w)` means column `v` is `der(w)`. Each column has at most one
/// derivative column, so the columns form disjoint chains `x → der(x) → der(der(x)) → …`; the
/// last column of a chain is its *highest* derivative, the first its *base*.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DerivativeChain {
    /// `der_of[v] = Some(w)`: `v = der(w)`. Length = number of columns.
    der_of: Vec<Option<VarIdx>>,
    /// Inverse map: `derivative[w] = Some(v)`: `v = der(w)`. Length = number of columns.
    derivative: Vec<Option<VarIdx>>,
}

impl DerivativeChain {
    /// Validates `der_of` (`der_of[v] = Some(w)` means `v = der(w)`).
    ///
    /// # Errors
    /// [`StructureError::DerivativeOutOfRange`], [`StructureError::DuplicateDerivative`] or
    /// [`StructureError::DerivativeCycle`].
    pub fn new(der_of: &[Option<VarIdx>]) -> Result<Self, StructureError> {
        let n = der_of.len();
        let mut derivative: Vec<Option<VarIdx>> = vec![None; n];
        for (i, &w) in der_of.iter().enumerate() {
            let v = VarIdx(i as u32);
            let Some(w) = w else { continue };
            if w.index() >= n {
                return Err(StructureError::DerivativeOutOfRange {
                    var: v,
                    of: w,
                    n_vars: n,
                });
            }
            if let Some(first) = derivative[w.index()] {
                return Err(StructureError::DuplicateDerivative {
                    of: w,
                    first,
                    second: v,
                });
            }
            derivative[w.index()] = Some(v);
        }
        // With unique derivatives the columns form paths and cycles; a cycle is a component in
        // which no column is a base. Walk each chain upward from its base: every column reached
        // is acyclic, and anything never reached lies on a cycle.
        let mut reached = vec![false; n];
        for (i, w) in der_of.iter().enumerate() {
            if w.is_some() {
                continue;
            }
            let mut cur = Some(VarIdx(i as u32));
            while let Some(c) = cur {
                reached[c.index()] = true;
                cur = derivative[c.index()];
            }
        }
        if let Some(i) = reached.iter().position(|&r| !r) {
            return Err(StructureError::DerivativeCycle {
                var: VarIdx(i as u32),
            });
        }
        Ok(DerivativeChain {
            der_of: der_of.to_vec(),
            derivative,
        })
    }

    /// A chain structure over `n` columns with no derivatives at all (a purely algebraic system).
    pub fn algebraic(n: usize) -> Self {
        DerivativeChain {
            der_of: vec![None; n],
            derivative: vec![None; n],
        }
    }

    /// Number of columns.
    pub fn n_vars(&self) -> usize {
        self.der_of.len()
    }

    /// `Some(w)` if column `v` is `der(w)`.
    pub fn derivative_of(&self, v: VarIdx) -> Option<VarIdx> {
        self.der_of[v.index()]
    }

    /// The column holding `der(w)`, if there is one.
    pub fn derivative(&self, w: VarIdx) -> Option<VarIdx> {
        self.derivative[w.index()]
    }

    /// True if no column is `der(v)`: `v` is an unknown of the index-1 formulation.
    pub fn is_highest(&self, v: VarIdx) -> bool {
        self.derivative[v.index()].is_none()
    }

    /// The highest derivative in `v`'s chain (`v` itself if nothing differentiates it).
    pub fn highest(&self, v: VarIdx) -> VarIdx {
        let mut cur = v;
        while let Some(d) = self.derivative[cur.index()] {
            cur = d;
        }
        cur
    }

    /// The undifferentiated column at the start of `v`'s chain.
    pub fn base(&self, v: VarIdx) -> VarIdx {
        let mut cur = v;
        while let Some(w) = self.der_of[cur.index()] {
            cur = w;
        }
        cur
    }

    /// How many times `base(v)` is differentiated to give `v` (0 for a base column).
    pub fn order(&self, v: VarIdx) -> u32 {
        let mut cur = v;
        let mut k = 0;
        while let Some(w) = self.der_of[cur.index()] {
            cur = w;
            k += 1;
        }
        k
    }

    /// Mask of the unknowns of the index-1 formulation: `mask[v]` is true iff `v` is the highest
    /// derivative of its chain. Length = number of columns.
    pub fn unknown_mask(&self) -> Vec<bool> {
        self.derivative.iter().map(Option::is_none).collect()
    }

    /// Appends a new column `der(w)` and returns it.
    ///
    /// # Panics
    /// If `w` already has a derivative column (index reduction must reuse it).
    pub fn push_derivative(&mut self, w: VarIdx) -> VarIdx {
        assert!(
            self.derivative[w.index()].is_none(),
            "column {w:?} already has a derivative"
        );
        let v = VarIdx(self.der_of.len() as u32);
        self.der_of.push(Some(w));
        self.derivative.push(None);
        self.derivative[w.index()] = Some(v);
        v
    }

    /// The raw map, `as_slice()[v] = Some(w)` meaning `v = der(w)`.
    pub fn as_slice(&self) -> &[Option<VarIdx>] {
        &self.der_of
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(i: u32) -> VarIdx {
        VarIdx(i)
    }

    #[test]
    fn chains_report_base_highest_and_order() {
        // 0 = x, 1 = der(x), 2 = der(der(x)), 3 = z.
        let c = DerivativeChain::new(&[None, Some(v(0)), Some(v(1)), None]).unwrap();
        assert_eq!(c.highest(v(0)), v(2));
        assert_eq!(c.highest(v(3)), v(3));
        assert_eq!(c.base(v(2)), v(0));
        assert_eq!((c.order(v(0)), c.order(v(1)), c.order(v(2))), (0, 1, 2));
        assert_eq!(c.unknown_mask(), vec![false, false, true, true]);
        assert_eq!(c.derivative(v(1)), Some(v(2)));
        assert_eq!(c.derivative_of(v(1)), Some(v(0)));
    }

    #[test]
    fn push_derivative_extends_chain() {
        let mut c = DerivativeChain::new(&[None, Some(v(0))]).unwrap();
        let d = c.push_derivative(v(1));
        assert_eq!(d, v(2));
        assert_eq!(c.highest(v(0)), v(2));
        assert_eq!(c.order(d), 2);
    }

    #[test]
    fn malformed_maps_are_rejected() {
        assert_eq!(
            DerivativeChain::new(&[None, Some(v(7))]),
            Err(StructureError::DerivativeOutOfRange {
                var: v(1),
                of: v(7),
                n_vars: 2
            })
        );
        assert_eq!(
            DerivativeChain::new(&[None, Some(v(0)), Some(v(0))]),
            Err(StructureError::DuplicateDerivative {
                of: v(0),
                first: v(1),
                second: v(2)
            })
        );
        // 0 = der(1), 1 = der(0): a cycle with no base; column 2 is fine.
        assert!(matches!(
            DerivativeChain::new(&[Some(v(1)), Some(v(0)), None]),
            Err(StructureError::DerivativeCycle { .. })
        ));
        // Self-derivative.
        assert!(matches!(
            DerivativeChain::new(&[Some(v(0))]),
            Err(StructureError::DerivativeCycle { var }) if var == v(0)
        ));
    }
}
