//! Typed indices of the reduced system and the names tables they index.
//!
//! Three index spaces meet in the reduction and must never be mixed: flat variables (the
//! flattener's declaration order, what gets recorded), integrator slots (`y[i]`, decided by the
//! layout stage) and parameters (`p[k]`, the flattener's order, unchanged by the reduction).
//! Each is a newtype, so passing a flat variable where a slot is meant does not compile. Events
//! get an id of their own for the same reason (they index the user root functions).
//!
//! The expression arena itself stays untyped (`Symbol::Var(u32)`, see `expr::arena`): the ids
//! convert to symbols only where a stage builds or reads expressions, and the module docs of
//! [`reduce`](super) say which index space the symbols of an expression are in.

use std::collections::HashMap;
use std::fmt;
use std::marker::PhantomData;

use crate::expr::Symbol;
use crate::units::Dimension;

pub(crate) use sealed::TypedIndex;

mod sealed {
    /// An index type: a `u32` newtype that converts to and from a position in its table. Sealed
    /// (unnameable outside the crate), so ids come only from the tables that define them.
    pub trait TypedIndex: Copy + Eq + std::hash::Hash + std::fmt::Debug {
        /// The id at position `i`.
        fn from_index(i: usize) -> Self;
        /// The position in its table.
        fn index(self) -> usize;
    }
}

macro_rules! index_type {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(u32);

        impl TypedIndex for $name {
            fn from_index(i: usize) -> Self {
                // Tables are built from arenas and vectors addressed by u32 (`Symbol`), so every
                // position fits.
                Self(i as u32)
            }
            fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl $name {
            /// The position in its table.
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }
    };
}

index_type!(
    /// A flat variable: position in `FlatModel::vars`, the column of the recorded trajectory.
    FlatVarId
);
index_type!(
    /// An integrator slot: `y[i]` and `y'[i]` (states first, then algebraic unknowns).
    SlotId
);
index_type!(
    /// A parameter: `p[k]`, position in `FlatModel::params`.
    ParamId
);
index_type!(
    /// An event (a `when` clause): position in the model's list of events.
    EventId
);
index_type!(
    /// A discrete variable: position in `FlatModel::discrete` (its value is the parameter
    /// after the model's parameters at that position).
    DiscreteId
);

impl FlatVarId {
    /// The variable as a symbol of a flat-indexed expression.
    pub(crate) fn var(self) -> Symbol {
        Symbol::Var(self.0)
    }

    /// Its derivative as a symbol of a flat-indexed expression.
    pub(crate) fn der(self) -> Symbol {
        Symbol::Der(self.0)
    }

    /// The flattener's raw index (events and aliases are stored with it).
    pub(crate) fn from_raw(v: u32) -> Self {
        Self(v)
    }
}

impl SlotId {
    /// `y[i]` as a symbol of a slot-indexed expression.
    pub(crate) fn var(self) -> Symbol {
        Symbol::Var(self.0)
    }

    /// `y'[i]` as a symbol of a slot-indexed expression.
    pub(crate) fn der(self) -> Symbol {
        Symbol::Der(self.0)
    }
}

/// An unknown of the flat system as the structural analysis sees it: a variable, or the
/// derivative of a state (a column of the incidence graph).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Unknown {
    /// The variable itself.
    Var(FlatVarId),
    /// `der(v)`.
    Der(FlatVarId),
}

impl Unknown {
    /// The unknown a flat-indexed symbol stands for (none for time and parameters).
    pub(crate) fn of(s: Symbol) -> Option<Self> {
        match s {
            Symbol::Var(v) => Some(Self::Var(FlatVarId(v))),
            Symbol::Der(v) => Some(Self::Der(FlatVarId(v))),
            Symbol::Time | Symbol::Param(_) | Symbol::Disc(_) => None,
        }
    }

    /// As a symbol of a flat-indexed expression.
    pub(crate) fn symbol(self) -> Symbol {
        match self {
            Self::Var(v) => v.var(),
            Self::Der(v) => v.der(),
        }
    }

    /// The variable (for `der(v)`, `v`).
    pub(crate) fn variable(self) -> FlatVarId {
        match self {
            Self::Var(v) | Self::Der(v) => v,
        }
    }
}

/// The names of one kind of entity, indexed by its id, with a lookup by name built once.
///
/// Names are unique in practice (flattening gives every variable and parameter its dotted
/// path); should two coincide, the lookup returns the first, as a linear search would.
#[derive(Clone)]
pub struct Names<I> {
    names: Vec<String>,
    lookup: HashMap<String, u32>,
    _id: PhantomData<I>,
}

impl<I> fmt::Debug for Names<I> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(&self.names).finish()
    }
}

impl<I: TypedIndex> Names<I> {
    /// The table of `names`, id `i` for `names[i]`.
    pub(crate) fn new(names: Vec<String>) -> Self {
        let mut lookup = HashMap::with_capacity(names.len());
        for (i, n) in names.iter().enumerate() {
            lookup.entry(n.clone()).or_insert(i as u32);
        }
        Self {
            names,
            lookup,
            _id: PhantomData,
        }
    }

    /// The id of `name`.
    pub fn get(&self, name: &str) -> Option<I> {
        self.lookup.get(name).map(|&i| I::from_index(i as usize))
    }

    /// The name of `id`.
    pub fn name(&self, id: I) -> &str {
        &self.names[id.index()]
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether the table is empty.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Every id, in order.
    pub fn ids(&self) -> impl Iterator<Item = I> + '_ {
        (0..self.names.len()).map(I::from_index)
    }

    /// `(id, name)` in order.
    pub fn iter(&self) -> impl Iterator<Item = (I, &str)> + '_ {
        self.names
            .iter()
            .enumerate()
            .map(|(i, n)| (I::from_index(i), n.as_str()))
    }

    /// The names in id order (to join, print or record).
    pub fn as_slice(&self) -> &[String] {
        &self.names
    }
}

/// A names table with one item per entry (events, parameters): `table[id]` is the item.
#[derive(Clone, Debug)]
pub struct Table<I, T> {
    names: Names<I>,
    items: Vec<T>,
}

impl<I: TypedIndex, T> Table<I, T> {
    /// The table of `(name, item)` pairs, in id order.
    pub(crate) fn new(entries: Vec<(String, T)>) -> Self {
        let (names, items) = entries.into_iter().unzip();
        Self {
            names: Names::new(names),
            items,
        }
    }

    /// The same names with each item mapped by `f`.
    pub(crate) fn map<U>(&self, f: impl FnMut(&T) -> U) -> Table<I, U> {
        Table {
            names: self.names.clone(),
            items: self.items.iter().map(f).collect(),
        }
    }

    /// The names.
    pub fn names(&self) -> &Names<I> {
        &self.names
    }

    /// The id of the entry called `name`.
    pub fn get(&self, name: &str) -> Option<I> {
        self.names.get(name)
    }

    /// The name of `id`.
    pub fn name(&self, id: I) -> &str {
        self.names.name(id)
    }

    /// The items in id order.
    pub fn items(&self) -> &[T] {
        &self.items
    }

    /// `(id, name, item)` in order.
    pub fn iter(&self) -> impl Iterator<Item = (I, &str, &T)> + '_ {
        self.names
            .iter()
            .zip(&self.items)
            .map(|((i, n), t)| (i, n, t))
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// Whether the table is empty.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
}

impl<I: TypedIndex, T> std::ops::Index<I> for Table<I, T> {
    type Output = T;
    fn index(&self, id: I) -> &T {
        &self.items[id.index()]
    }
}

/// What the simulator needs to know about one parameter besides its value.
#[derive(Clone, Debug)]
pub struct ParamInfo {
    /// Declared unit text (values are SI).
    pub unit: String,
    /// Dimension of the declared unit.
    pub dim: Dimension,
    /// Whether a caller may override the value: `false` for a parameter declared `final` in
    /// the model file (`FlatParam::is_final`, copied in `reduce::layout`), which
    /// `sim::ParamSet` then refuses to set.
    pub settable: bool,
}

/// The parameters of a model: names (with lookup) and what each one is.
pub type ParamTable = Table<ParamId, ParamInfo>;
