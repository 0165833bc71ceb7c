//! Errors found while flattening: each names the file and line, and the model's own names.

use thiserror::Error;

use crate::model::Location;

/// A model could not be flattened.
#[derive(Debug, Error)]
pub enum FlattenError {
    /// A discrete variable, `pre()` or an event action used where it cannot be.
    #[error("{loc}: {context}: {problem}")]
    Discrete {
        /// Where.
        loc: Location,
        /// The name involved.
        name: String,
        /// What was being read.
        context: String,
        /// What is wrong, and what to do instead.
        problem: String,
    },
    /// A component or connector type that is not defined.
    #[error("{loc}: unknown {kind} type `{name}`{}", hint(.suggestion))]
    UnknownType {
        /// Where it is named.
        loc: Location,
        /// `component` or `connector`.
        kind: &'static str,
        /// The name.
        name: String,
        /// The closest defined name.
        suggestion: Option<String>,
    },
    /// A component type that extends itself, directly or through its bases.
    #[error("{loc}: `extends` cycle: {}", .cycle.join(" -> "))]
    ExtendsCycle {
        /// The `extends` entry that closes the cycle.
        loc: Location,
        /// The type.
        name: String,
        /// The types of the cycle, from `name` back to `name`.
        cycle: Vec<String>,
    },
    /// A component type that contains an instance of itself, directly or through its
    /// sub-components (its instance tree would be infinite).
    #[error("{loc}: component type `{name}` contains itself: {}", .cycle.join(" -> "))]
    InstanceCycle {
        /// The sub-component declaration that closes the cycle.
        loc: Location,
        /// The type.
        name: String,
        /// From the outer instance of `name` to the inner one, each `instance (Type)`.
        cycle: Vec<String>,
    },
    /// `extends` or sub-components nested past their limit
    /// ([`MAX_EXTENDS_DEPTH`](super::expand::MAX_EXTENDS_DEPTH),
    /// [`MAX_INSTANCE_DEPTH`](super::instantiate::MAX_INSTANCE_DEPTH)).
    #[error(
        "{loc}: {what} nested more than {limit} levels deep (at `{name}`); the limit keeps \
             loading bounded (docs/model-format.md, Limitations)"
    )]
    TooDeep {
        /// The declaration that goes past the limit.
        loc: Location,
        /// `extends` or `sub-components`.
        what: &'static str,
        /// The limit.
        limit: usize,
        /// The type (extends) or instance path (sub-components) past the limit.
        name: String,
    },
    /// Two declarations with one name in one component.
    #[error(
        "{loc}: `{name}` is declared twice in component type `{component}` (first at {previous})"
    )]
    DuplicateName {
        /// The second declaration.
        loc: Location,
        /// The name.
        name: String,
        /// The component type.
        component: String,
        /// The first declaration.
        previous: Location,
    },
    /// A name in an equation, value or connection that does not exist.
    #[error("{loc}: unknown name `{name}` in {context}{}", hint(.suggestion))]
    UnknownName {
        /// Where the name is written.
        loc: Location,
        /// The name.
        name: String,
        /// What was being read (`equation "v = R*i" of R1 (Resistor)`).
        context: String,
        /// The closest known name.
        suggestion: Option<String>,
    },
    /// Expression text that does not parse.
    #[error("{loc}: {message} in {context}")]
    Syntax {
        /// Where.
        loc: Location,
        /// The parser's message.
        message: String,
        /// What was being read.
        context: String,
    },
    /// A unit that cannot be read, or a value whose unit does not fit its declaration.
    #[error("{loc}: {message}")]
    Unit {
        /// Where.
        loc: Location,
        /// What is wrong (names the unit and the quantity).
        message: String,
    },
    /// An equation whose two sides (or two terms) have different dimensions.
    #[error("{loc}: dimension mismatch in {context}: {detail} (in `{term}`)")]
    Dimension {
        /// What disagrees, in words.
        detail: String,
        /// Where the equation is.
        loc: Location,
        /// The equation.
        context: String,
        /// The subexpression where they meet.
        term: String,
    },
    /// A parameter without a value.
    #[error("{loc}: parameter `{name}` has no value: give it one in its declaration or where the component is used")]
    MissingValue {
        /// Where it is declared.
        loc: Location,
        /// Its flat name.
        name: String,
    },
    /// A modification of a parameter declared `final`.
    #[error("{loc}: parameter `{name}` is final (declared at {declared}): its value is derived and cannot be changed")]
    FinalModified {
        /// Where the modification is written.
        loc: Location,
        /// The parameter's flat name.
        name: String,
        /// Where the parameter is declared.
        declared: Location,
    },
    /// A `final` parameter without a value (nothing could ever give it one).
    #[error("{loc}: parameter `{name}` is final but has no value")]
    FinalWithoutValue {
        /// Where it is declared.
        loc: Location,
        /// Its flat name.
        name: String,
    },
    /// Parameters whose values depend on each other.
    #[error("{loc}: parameter values depend on each other: {}", .names.join(" -> "))]
    ParameterCycle {
        /// Where the first is declared.
        loc: Location,
        /// The cycle.
        names: Vec<String>,
    },
    /// A parameter or start value that refers to a variable.
    #[error("{loc}: `{name}` is a variable; {context} may only use parameters")]
    NotAParameter {
        /// Where.
        loc: Location,
        /// The variable.
        name: String,
        /// What was being read.
        context: String,
    },
    /// A modification of something the sub-component does not have.
    #[error("{loc}: `{name}` is not a {what} of {instance}{}", hint(.suggestion))]
    BadModification {
        /// Where.
        loc: Location,
        /// The modified name.
        name: String,
        /// `parameter` or `variable`.
        what: &'static str,
        /// The instance and its type (`arm (Segment)`).
        instance: String,
        /// The closest name it has.
        suggestion: Option<String>,
    },
    /// A connection end that is not a connector, or connectors of different types.
    #[error("{loc}: {message}")]
    Connection {
        /// Where.
        loc: Location,
        /// What is wrong.
        message: String,
    },
    /// A `reinit` of something that is not a variable.
    #[error("{loc}: reinit target `{name}` is not a variable of {instance}")]
    BadReinit {
        /// Where.
        loc: Location,
        /// The name.
        name: String,
        /// The instance.
        instance: String,
    },
    /// A redeclaration of an instance the model does not have.
    #[error("{loc}: cannot redeclare `{path}`: `{root}` has no such sub-component instance")]
    BadRedeclare {
        /// Where it was asked for.
        loc: Location,
        /// The instance path.
        path: String,
        /// The top-level type.
        root: String,
    },
    /// The model names no component to simulate.
    #[error("no model to simulate: add `model = \"Name\"` to the file or pass --model (defined: {})", .available.join(", "))]
    NoRoot {
        /// The component types that are defined.
        available: Vec<String>,
    },
}

fn hint(s: &Option<String>) -> String {
    s.as_ref()
        .map(|s| format!(" (did you mean `{s}`?)"))
        .unwrap_or_default()
}

/// The candidate closest to `name` by edit distance, if it is close enough to be a likely typo.
pub fn suggest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    let limit = (name.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (edit_distance(name, c), c))
        .filter(|&(d, _)| d <= limit)
        .min()
        .map(|(_, c)| c.to_string())
}

/// Levenshtein distance (insert, delete, substitute, each cost 1).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestions_find_typos_only() {
        assert_eq!(
            suggest("Resitor", ["Resistor", "Capacitor"]),
            Some("Resistor".into())
        );
        assert_eq!(suggest("x", ["Resistor"]), None);
    }
}
