//! The shared library exports exactly the FMI functions: every exported
//! function symbol starts with `fmi2`, and every function the standard
//! requires of a co-simulation FMU is there.

use std::path::PathBuf;
use std::process::Command;

const REQUIRED: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// The cdylib cargo built with this test: in the deps directory beside the
/// test executable (`cargo test`), or uplifted next to it (`cargo build`).
fn library() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let deps = exe.parent().expect("target/<profile>/deps/<test>");
    let in_deps = deps.join("libjiles_atherton.so");
    match deps.parent() {
        Some(profile_dir) if !in_deps.exists() => profile_dir.join("libjiles_atherton.so"),
        _ => in_deps,
    }
}

#[test]
fn only_fmi2_functions_are_exported() {
    let lib = library();
    assert!(lib.exists(), "{} not built", lib.display());
    let out = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&lib)
        .output()
        .expect("nm runs (binutils)");
    assert!(
        out.status.success(),
        "nm failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let functions: Vec<&str> = text
        .lines()
        .filter_map(|l| {
            let mut f = l.split_whitespace().rev();
            let name = f.next()?;
            let kind = f.next()?;
            matches!(kind, "T" | "t" | "W" | "i").then_some(name)
        })
        .collect();
    let foreign: Vec<&&str> = functions
        .iter()
        .filter(|n| !n.starts_with("fmi2"))
        .collect();
    assert!(
        foreign.is_empty(),
        "non-FMI functions exported: {foreign:?}"
    );
    for f in REQUIRED {
        assert!(functions.contains(&f), "{f} is not exported");
    }
    assert_eq!(functions.len(), REQUIRED.len(), "{functions:?}");
}
