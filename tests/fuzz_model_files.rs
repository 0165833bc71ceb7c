//! No input panics: mutated versions of real model files (characters deleted, inserted or
//! replaced at random places, lines swapped) go through the whole pipeline -- load, flatten,
//! reduce, compile and a short simulation -- and must come back as `Ok` or as an error, never
//! as a panic. Proptest shrinks any panicking case to a minimal mutation.

use std::path::Path;

use fairway::format::Loader;
use fairway::pipeline::compile_file;
use fairway::sim::{simulate, OutputTimes, SimOptions};
use proptest::prelude::*;

const SOURCES: [&str; 4] = [
    include_str!("../models/reference/bouncing_ball.toml"),
    include_str!("../models/reference/pendulum.toml"),
    include_str!("../models/reference/robertson.toml"),
    include_str!("../models/reference/resistor_network.toml"),
];

const ELECTRICAL: &str = include_str!("../models/library/electrical.toml");

/// Characters that matter to TOML and to the expression grammar, plus ordinary ones.
const ALPHABET: &[u8] = b"=[]{}\",.'#()+-*/^<>0123456789 \nabcdefxyzAB_der";

#[derive(Clone, Debug)]
enum Edit {
    Delete(usize),
    Insert(usize, u8),
    Replace(usize, u8),
    SwapLines(usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        any::<usize>().prop_map(Edit::Delete),
        (any::<usize>(), prop::sample::select(ALPHABET)).prop_map(|(i, c)| Edit::Insert(i, c)),
        (any::<usize>(), prop::sample::select(ALPHABET)).prop_map(|(i, c)| Edit::Replace(i, c)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::SwapLines(a, b)),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for e in edits {
        let n = bytes.len().max(1);
        match *e {
            Edit::Delete(i) if !bytes.is_empty() => {
                bytes.remove(i % n);
            }
            Edit::Insert(i, c) => bytes.insert(i % (bytes.len() + 1), c),
            Edit::Replace(i, c) if !bytes.is_empty() => bytes[i % n] = c,
            Edit::SwapLines(a, b) => {
                let s = String::from_utf8_lossy(&bytes).into_owned();
                let mut lines: Vec<&str> = s.lines().collect();
                if !lines.is_empty() {
                    let (a, b) = (a % lines.len(), b % lines.len());
                    lines.swap(a, b);
                }
                bytes = lines.join("\n").into_bytes();
            }
            _ => {}
        }
    }
    // Mutations keep ASCII, so this never loses anything for these sources.
    String::from_utf8_lossy(&bytes).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn mutated_model_files_never_panic(which in 0..SOURCES.len(), edits in prop::collection::vec(edit(), 1..4)) {
        let text = apply(SOURCES[which], &edits);
        // Laid out like models/ so `uses = ["../library/electrical.toml"]` resolves.
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::create_dir_all(dir.path().join("reference")).expect("mkdir");
        std::fs::create_dir_all(dir.path().join("library")).expect("mkdir");
        std::fs::write(dir.path().join("library/electrical.toml"), ELECTRICAL).expect("write");
        let path = dir.path().join("reference/model.toml");
        std::fs::write(&path, &text).expect("write");
        // Errors are the expected outcome for most mutations; only a panic fails the test.
        if let Ok((_, model)) = compile_file(&Loader::new(), Path::new(&path), None) {
            let opts = SimOptions {
                t_end: 0.01,
                output: OutputTimes::Interval(0.005),
                max_steps: 2_000,
                ..SimOptions::default()
            };
            let _ = simulate(&model, &model.default_parameters(), &opts);
        }
    }
}

/// A generated structure of component types: for each of up to eight types (`C0`, the root, to
/// `C7`), its sub-components and its bases (each a type index, possibly its own or one that
/// leads back to it), and whether the file `uses` a chain of `depth` further files, the last
/// possibly using the first again.
#[derive(Clone, Debug)]
struct Structure {
    types: Vec<(Vec<usize>, Vec<usize>)>,
    /// A chain of `depth` sub-component types below `C0` (`D0` contains `D1` ...), past the
    /// instance depth limit when large.
    chain: usize,
    uses: usize,
    uses_cycle: bool,
}

fn structure() -> impl Strategy<Value = Structure> {
    let ty = |n: usize| {
        (
            prop::collection::vec(0..n, 0..3),
            prop::collection::vec(0..n, 0..2),
        )
    };
    (1usize..8)
        .prop_flat_map(move |n| prop::collection::vec(ty(n), n))
        .prop_flat_map(|types| {
            (
                Just(types),
                prop_oneof![Just(0usize), 1usize..100],
                prop_oneof![Just(0usize), 1usize..100],
                any::<bool>(),
            )
        })
        .prop_map(|(types, chain, uses, uses_cycle)| Structure {
            types,
            chain,
            uses,
            uses_cycle,
        })
}

/// Writes the structure as model files in `dir`; the path of the root file.
fn write_structure(dir: &Path, s: &Structure) -> std::path::PathBuf {
    let decay = "variables.x = { unit = \"1\", start = 1 }\n\
                 parameters.k = { unit = \"1/s\", value = 1 }\n\
                 equations = [\"der(x) = -k*x\"]\n";
    let mut text = String::new();
    if s.uses > 0 {
        text.push_str("uses = [\"u1.toml\"]\n");
    }
    text.push_str("model = \"C0\"\n");
    for (i, (subs, bases)) in s.types.iter().enumerate() {
        text.push_str(&format!("[component.C{i}]\n"));
        if !bases.is_empty() {
            let list: Vec<String> = bases.iter().map(|b| format!("\"C{b}\"")).collect();
            text.push_str(&format!("extends = [{}]\n", list.join(", ")));
        }
        if i == 0 {
            text.push_str(decay);
            if s.chain > 0 {
                text.push_str("components.d = { type = \"D0\" }\n");
            }
        }
        for (j, sub) in subs.iter().enumerate() {
            text.push_str(&format!("components.s{j} = {{ type = \"C{sub}\" }}\n"));
        }
    }
    for i in 0..s.chain {
        text.push_str(&format!("[component.D{i}]\n{decay}"));
        if i + 1 < s.chain {
            text.push_str(&format!("components.d = {{ type = \"D{}\" }}\n", i + 1));
        }
    }
    for i in 1..=s.uses {
        let next = if i < s.uses {
            format!("uses = [\"u{}.toml\"]\n", i + 1)
        } else if s.uses_cycle {
            "uses = [\"u1.toml\"]\n".to_string()
        } else {
            String::new()
        };
        std::fs::write(dir.join(format!("u{i}.toml")), next).expect("write");
    }
    let path = dir.join("root.toml");
    std::fs::write(&path, text).expect("write");
    path
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Components that contain or extend themselves (directly or through others), deep chains of
    /// sub-components and of `uses`, and `uses` cycles: loading and flattening end with a result
    /// or an error naming a file and line, never with a stack overflow (which would abort this
    /// whole test binary).
    #[test]
    fn generated_recursive_structures_end_with_a_located_error(s in structure()) {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = write_structure(dir.path(), &s);
        if let Err(e) = compile_file(&Loader::new(), &path, None) {
            let text = e.to_string();
            prop_assert!(text.contains(".toml:"), "no file:line in `{}` for {:?}", text, s);
        }
    }
}
