//! The JSON format of the parameter file, against files written out by hand:
//! what they read as, what a file is written as, and what is refused with
//! which message.

use ja_parameter_file::{CurveName, FitErrors, FitRecord, LoopError, ParameterFile};
use ja_physics::{Anisotropy, Curve, RawParams, MU0};

/// A file as ja-fit writes it, byte for byte (the fit of an Ising curve to
/// two loops).
const ISING_FIT: &str = r#"{
  "Ms": 257735.5,
  "a": 60.357,
  "alpha": 0.000178751,
  "k": 24.1512,
  "c": 0.831158,
  "anhysteretic": "Ising",
  "errors": {
    "definition": "RMS of M_fit - M_data over max|M_data|",
    "loops": [
      {
        "loop": "1",
        "points": 129,
        "nrms": 0.0186
      },
      {
        "loop": "2",
        "points": 130,
        "nrms": 0.0071
      }
    ],
    "overall": 0.0129
  },
  "fit": {
    "input": "ferrite.csv",
    "ms_fixed": false,
    "evaluations": 422,
    "seconds": 0.19
  }
}"#;

/// A file as ja-fit writes it for the mixed anisotropic curve, without its
/// records.
const MIXED: &str = r#"{
  "Ms": 1290000.0,
  "a": 9.5,
  "alpha": 0.0,
  "k": 21.6,
  "c": 0.487,
  "anhysteretic": "Mixed",
  "K_an": 150.0,
  "psi": 0.0,
  "t": 0.613,
  "beta": 9.74
}"#;

fn raw(ms: f64, a: f64, alpha: f64, k: f64, c: f64) -> RawParams {
    RawParams { ms, a, alpha, k, c }
}

#[test]
fn a_file_of_ja_fit_reads_as_its_values_and_is_written_back_as_it_was() {
    let file = ParameterFile::from_json(ISING_FIT).expect("valid");
    assert_eq!(
        file.raw(),
        raw(257735.5, 60.357, 0.000178751, 24.1512, 0.831158)
    );
    assert_eq!(file.anhysteretic, Some(CurveName::Ising));
    assert_eq!(file.anisotropy(), Ok(None));
    assert_eq!(
        file.errors,
        Some(FitErrors {
            definition: "RMS of M_fit - M_data over max|M_data|".into(),
            loops: vec![
                LoopError {
                    id: "1".into(),
                    points: 129,
                    nrms: 0.0186
                },
                LoopError {
                    id: "2".into(),
                    points: 130,
                    nrms: 0.0071
                },
            ],
            overall: 0.0129,
        })
    );
    assert_eq!(
        file.fit,
        Some(FitRecord {
            input: Some("ferrite.csv".into()),
            ms_fixed: false,
            evaluations: 422,
            seconds: 0.19,
        })
    );
    let model = file.model(Curve::Langevin).expect("valid parameters");
    assert_eq!(
        model.curve,
        Curve::Ising,
        "the file's curve, not the default"
    );
    assert_eq!(file.to_json().expect("writes"), ISING_FIT);
}

#[test]
fn a_file_built_from_the_fitted_values_is_written_as_ja_fit_writes_it() {
    let mut file = ParameterFile::new(
        raw(257735.5, 60.357, 0.000178751, 24.1512, 0.831158),
        Some(Curve::Ising),
        None,
    );
    file.errors = Some(FitErrors {
        definition: "RMS of M_fit - M_data over max|M_data|".into(),
        loops: vec![
            LoopError {
                id: "1".into(),
                points: 129,
                nrms: 0.0186,
            },
            LoopError {
                id: "2".into(),
                points: 130,
                nrms: 0.0071,
            },
        ],
        overall: 0.0129,
    });
    file.fit = Some(FitRecord {
        input: Some("ferrite.csv".into()),
        ms_fixed: false,
        evaluations: 422,
        seconds: 0.19,
    });
    assert_eq!(file.to_json().expect("writes"), ISING_FIT);
}

#[test]
fn the_keys_of_the_anisotropic_curves_read_and_are_written_back() {
    let file = ParameterFile::from_json(MIXED).expect("valid");
    let anisotropy = Anisotropy {
        k_an: 150.0,
        psi: 0.0,
        t: 0.613,
    };
    assert_eq!(file.anisotropy(), Ok(Some(anisotropy)));
    assert_eq!(file.beta, Some(9.74));
    // The curve is rebuilt from K_an, psi and t (psi = 0: cos(2 psi) = 1),
    // not taken from the informative beta.
    let model = file.model(Curve::Ising).expect("valid parameters");
    assert_eq!(
        model.curve,
        Curve::Anisotropic {
            beta: 150.0 / (MU0 * 1290000.0 * 9.5),
            t: 0.613
        }
    );
    assert_eq!(file.to_json().expect("writes"), MIXED);
}

#[test]
fn new_names_the_curve_and_writes_only_the_keys_it_has() {
    let p = raw(8e5, 1.2e5, 0.05, 4000.0, 0.2);
    let langevin = ParameterFile::new(p, Some(Curve::Langevin), None);
    assert_eq!(
        langevin.to_json().expect("writes"),
        "{\n  \"Ms\": 800000.0,\n  \"a\": 120000.0,\n  \"alpha\": 0.05,\n  \"k\": 4000.0,\n  \
         \"c\": 0.2,\n  \"anhysteretic\": \"Langevin\"\n}"
    );
    let no_curve = ParameterFile::new(p, None, None);
    assert_eq!(
        no_curve.to_json().expect("writes"),
        "{\n  \"Ms\": 800000.0,\n  \"a\": 120000.0,\n  \"alpha\": 0.05,\n  \"k\": 4000.0,\n  \
         \"c\": 0.2\n}"
    );
    let anisotropy = Anisotropy {
        k_an: 100.0,
        psi: 0.5,
        t: 1.0,
    };
    let beta = 2.5;
    for (t, name) in [(1.0, CurveName::Anisotropic), (0.4, CurveName::Mixed)] {
        let file = ParameterFile::new(
            p,
            Some(Curve::Anisotropic { beta, t }),
            Some(Anisotropy { t, ..anisotropy }),
        );
        assert_eq!(file.anhysteretic, Some(name));
        assert_eq!(file.beta, Some(beta));
        assert_eq!(
            (file.k_an, file.psi, file.t),
            (Some(100.0), Some(0.5), Some(t))
        );
    }
}

#[test]
fn a_file_without_a_curve_is_checked_with_the_default_one() {
    let file =
        ParameterFile::from_json(r#"{"Ms": 8e5, "a": 1.2e5, "alpha": 0.05, "k": 4000, "c": 0.2}"#)
            .expect("valid");
    assert_eq!(file.anhysteretic, None);
    assert_eq!(
        file.model(Curve::Langevin).expect("valid").curve,
        Curve::Langevin
    );
    assert_eq!(file.model(Curve::Ising).expect("valid").curve, Curve::Ising);
}

#[test]
fn the_curve_anisotropic_defaults_t_to_one() {
    let file = ParameterFile::from_json(
        r#"{"Ms": 1e6, "a": 10, "alpha": 0, "k": 20, "c": 0.5,
            "anhysteretic": "Anisotropic", "K_an": 50, "psi": 0}"#,
    )
    .expect("valid");
    assert_eq!(
        file.anisotropy(),
        Ok(Some(Anisotropy {
            k_an: 50.0,
            psi: 0.0,
            t: 1.0
        }))
    );
}

/// The message of a file refused when it is read.
fn read_error(json: &str) -> String {
    match ParameterFile::from_json(json) {
        Ok(file) => panic!("read {json} as {file:?}"),
        Err(e) => e,
    }
}

/// The message of a file read but refused when its model is built.
fn model_error(json: &str) -> String {
    let file = ParameterFile::from_json(json).expect("reads");
    match file.model(Curve::Ising) {
        Ok(model) => panic!("{json} gave the model {model:?}"),
        Err(e) => e,
    }
}

#[test]
fn malformed_files_are_refused_with_what_is_wrong() {
    for (json, message) in [
        (
            "42",
            "not a parameter file: invalid type: integer `42`, expected struct ParameterFile",
        ),
        (
            r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1}"#,
            "not a parameter file: missing field `c`",
        ),
        (
            r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 0, "kk": 2}"#,
            "not a parameter file: unknown field `kk`",
        ),
        (
            r#"{"ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 0}"#,
            "not a parameter file: unknown field `ms`",
        ),
        (
            r#"{"Ms": "1", "a": 1, "alpha": 0, "k": 1, "c": 0}"#,
            "not a parameter file: invalid type: string \"1\", expected f64",
        ),
        (
            r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 0, "anhysteretic": "Brillouin"}"#,
            "not a parameter file: unknown variant `Brillouin`",
        ),
        (
            r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 0,
                "fit": {"input": null, "ms_fixed": true, "evaluations": 1, "seconds": 0, "x": 1}}"#,
            "not a parameter file: unknown field `x`",
        ),
        (
            r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 0,
                "errors": {"definition": "", "loops": [{"loop": "1", "points": 2, "rms": 0}],
                           "overall": 0}}"#,
            "not a parameter file: unknown field `rms`",
        ),
    ] {
        let e = read_error(json);
        assert!(e.starts_with(message), "{json}: {e}");
    }
}

#[test]
fn parameters_out_of_their_ranges_are_refused_by_the_model() {
    assert_eq!(
        model_error(r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 1.5}"#),
        "invalid parameter c = 1.5: must satisfy 0 <= c < 1"
    );
    assert_eq!(
        model_error(
            r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 0, "anhysteretic": "Mixed",
                        "K_an": 1, "psi": 0}"#
        ),
        "\"t\" is missing (the curve is anisotropic)"
    );
    assert_eq!(
        model_error(
            r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 0,
                        "anhysteretic": "Anisotropic", "psi": 0}"#
        ),
        "\"K_an\" is missing (the curve is anisotropic)"
    );
    assert_eq!(
        model_error(
            r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 0, "anhysteretic": "Ising",
                        "K_an": 1}"#
        ),
        "\"K_an\", \"psi\" and \"t\" belong to the Anisotropic and Mixed curves only"
    );
    assert_eq!(
        model_error(
            r#"{"Ms": 1, "a": 1, "alpha": 0, "k": 1, "c": 0, "anhysteretic": "Mixed",
                        "K_an": 1, "psi": 2, "t": 0.5}"#
        ),
        "invalid parameter psi = 2: must satisfy 0 <= psi <= pi/2"
    );
}
