//! Damaged problem files never panic the reader: every prefix of every
//! example, and every example with one character deleted or replaced, gives
//! either a problem or an error that names the file.

use pathdyn_cli::problem::Problem;
use std::path::PathBuf;

#[test]
fn truncated_and_mutated_examples_give_errors_not_panics() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut errors = 0usize;
    for e in pathdyn_cli::examples::EXAMPLES {
        let file = root.join(e.name).join("problem.toml");
        let text = e.problem;
        let cuts: Vec<usize> = (0..=text.len()).filter(|&k| text.is_char_boundary(k)).collect();
        let mut variants: Vec<String> = cuts.iter().map(|&k| text[..k].to_string()).collect();
        for w in cuts.windows(2) {
            let (a, b) = (w[0], w[1]);
            variants.push(format!("{}{}", &text[..a], &text[b..]));
            for r in ["-", "n", "[", "\"", "9e999"] {
                variants.push(format!("{}{r}{}", &text[..a], &text[b..]));
            }
        }
        for v in &variants {
            if let Err(err) = Problem::from_toml_str(v, &file) {
                errors += 1;
                assert!(err.to_string().contains("problem.toml"), "{err}");
            }
        }
    }
    assert!(errors > 1000, "only {errors} damaged files were rejected");
}
