//! The bad models that only the layers above the model crate can see
//! (`tests/bad-models/system/`): element laws, ground connectivity. Each is
//! accepted by `ferrovia_model::compile` and refused by the builder or the
//! topology on its own (the independent check), and `ferrovia::load_model`
//! reports it located like the compiler's diagnostics (the snapshot).

use std::path::{Path, PathBuf};

use ferrovia::graph::Topology;
use ferrovia::{System, load_model};

const CORPUS: &str = "tests/bad-models/system";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn corpus() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(root().join(CORPUS))
        .expect("tests/bad-models/system exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .map(|p| p.file_stem().expect("name").to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn bad_models_system() {
    let names = corpus();
    assert!(names.len() >= 2, "{names:?}");
    let mut failures = Vec::new();
    // The working directory of a test is the crate: run from the root so
    // that the snapshots hold the relative path.
    std::env::set_current_dir(root()).expect("repository root");
    for name in names {
        let rel = format!("{CORPUS}/{name}.yaml");
        let text = std::fs::read_to_string(&rel).expect("readable");
        let description = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# Bad model: "))
            .unwrap_or_else(|| panic!("{rel}: first line `# Bad model: ...`"))
            .to_string();

        // Independent: the compiler accepts it, the builder or the graph refuses it.
        let (model, _) = ferrovia_model_compile(&rel);
        let builder = System::new(&model).err().map(|e| e.to_string());
        let graph = Topology::new(&model).connected_to_ground().err();
        if builder.is_none() && graph.is_none() {
            failures.push(format!(
                "{rel}: neither System::new nor the topology refuses it"
            ));
        }

        let report = match load_model(Path::new(&rel), &[]) {
            Ok(_) => {
                failures.push(format!("{rel}: accepted by ferrovia::load_model"));
                continue;
            }
            Err(r) => r,
        };
        for d in report.errors() {
            if d.loc.is_none() || d.path.is_empty() || d.hint.is_none() {
                failures.push(format!("{rel}: not located, no path or no hint: {d}"));
            }
        }
        insta::with_settings!({ description => description, omit_expression => true }, {
            insta::assert_snapshot!(name, report.render());
        });
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn ferrovia_model_compile(rel: &str) -> (ferrovia::Model, ferrovia::Report) {
    ferrovia::model::load_model(Path::new(rel), &[])
        .map_err(|r| r.render())
        .expect("the model crate alone accepts it")
}
