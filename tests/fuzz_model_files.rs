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
