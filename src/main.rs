//! The `fairway` command-line tool.
#![forbid(unsafe_code)]

fn main() {
    println!("fairway");
}
