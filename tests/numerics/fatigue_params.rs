//! Names, parameters, serialisation and bad input of the fatigue layer.

use myofatigue::fatigue::{
    drive_constant_target, parse_param_list, FatigueError, FatigueModel, FatigueModelKind,
    JointClass, Ma2009Params, MuscleFatigueInput, MuscleFatigueState, RestRecoveryVariant,
    SofReference, StudyParams, ThreeCompartmentParams, MAX_DRIVE_STEPS,
};

fn biceps() -> MuscleFatigueInput {
    MuscleFatigueInput::new("biceps", 430.75, JointClass::Elbow, "arm_flexor")
}

/// Every joint class prints its lower-case name and parses back from it (and
/// from upper case); serde uses the same names; an unknown name is an error
/// naming the text.
#[test]
fn joint_class_names_round_trip() {
    let names = [
        "elbow", "shoulder", "trunk", "knee", "ankle", "grip", "general",
    ];
    for (joint, name) in JointClass::ALL.into_iter().zip(names) {
        assert_eq!(joint.to_string(), name);
        assert_eq!(name.parse::<JointClass>(), Ok(joint));
        assert_eq!(name.to_uppercase().parse::<JointClass>(), Ok(joint));
        let json = serde_json::to_string(&joint).expect("serialise");
        assert_eq!(json, format!("\"{name}\""));
        assert_eq!(
            serde_json::from_str::<JointClass>(&json).expect("deserialise"),
            joint
        );
    }
    assert_eq!(
        "wrist".parse::<JointClass>(),
        Err(FatigueError::UnknownJoint("wrist".into()))
    );
}

/// Model names round-trip through Display/FromStr; parsing gives defaults
/// (3CC-r with joint-based F, R); an unknown name is an error naming it.
#[test]
fn model_kind_names_round_trip() {
    for name in FatigueModelKind::NAMES {
        let kind: FatigueModelKind = name.parse().expect("known model");
        assert_eq!(kind.to_string(), name);
        assert_eq!(kind.build().name(), name);
        assert_eq!(FatigueModel::name(&kind), name);
    }
    assert_eq!(
        "3CC-R".parse::<FatigueModelKind>(),
        Ok(FatigueModelKind::ThreeCompartment(
            ThreeCompartmentParams::default()
        ))
    );
    assert_eq!(
        "xia".parse::<FatigueModelKind>(),
        Err(FatigueError::UnknownModel("xia".into()))
    );
}

/// Rest variants and state-of-fatigue references round-trip through
/// Display/FromStr; unknown names are errors.
#[test]
fn rest_variant_and_sof_reference_names_round_trip() {
    for variant in [
        RestRecoveryVariant::WhileRelaxing,
        RestRecoveryVariant::FullRestOnly,
    ] {
        assert_eq!(
            variant.to_string().parse::<RestRecoveryVariant>(),
            Ok(variant)
        );
    }
    assert_eq!(
        "full_rest_only".parse(),
        Ok(RestRecoveryVariant::FullRestOnly)
    );
    assert!(matches!(
        "sometimes".parse::<RestRecoveryVariant>(),
        Err(FatigueError::UnknownRestVariant(_))
    ));
    for reference in [SofReference::CurrentStrength, SofReference::MaxStrength] {
        assert_eq!(reference.to_string().parse::<SofReference>(), Ok(reference));
    }
    assert!(matches!(
        "fresh".parse::<SofReference>(),
        Err(FatigueError::UnknownSofReference(_))
    ));
}

/// Every kind, with non-default parameters, survives a JSON round trip; the
/// tag is `model`; unknown fields are refused; missing fields take defaults.
#[test]
fn model_kind_serde_round_trips_with_parameters() {
    let kinds = [
        FatigueModelKind::Study(StudyParams {
            rate_override: Some(0.004),
            other_rate_per_percent: Some(0.001),
            ..StudyParams::default()
        }),
        FatigueModelKind::Ma2009(Ma2009Params {
            k_per_min: 2.0,
            ..Ma2009Params::default()
        }),
        FatigueModelKind::ThreeCompartment(ThreeCompartmentParams {
            rest_variant: RestRecoveryVariant::FullRestOnly,
            ..ThreeCompartmentParams::for_joint(JointClass::Knee)
        }),
        FatigueModelKind::None,
    ];
    for kind in kinds {
        let json = serde_json::to_string(&kind).expect("serialise");
        assert!(
            json.contains(&format!("\"model\":\"{}\"", kind.name())),
            "{json}"
        );
        let back: FatigueModelKind = serde_json::from_str(&json).expect("deserialise");
        assert_eq!(back, kind);
    }
    let partial: FatigueModelKind =
        serde_json::from_str(r#"{"model":"ma2009","k_per_min":3.0}"#).expect("defaults");
    assert_eq!(
        partial,
        FatigueModelKind::Ma2009(Ma2009Params {
            k_per_min: 3.0,
            ..Ma2009Params::default()
        })
    );
    assert!(serde_json::from_str::<FatigueModelKind>(r#"{"model":"ma2009","kk":3.0}"#).is_err());
}

/// A muscle's fatigue state is plain data: it survives a JSON round trip,
/// compartments included.
#[test]
fn muscle_state_serde_round_trips() {
    let m = biceps();
    let model = ThreeCompartmentParams::default();
    let mut state = model.initial_state(&m);
    model.step(&m, &mut state, 200.0, 3.0);
    let json = serde_json::to_string(&state).expect("serialise");
    assert_eq!(
        serde_json::from_str::<MuscleFatigueState>(&json).expect("deserialise"),
        state
    );
}

/// The command-line keys set the documented fields of each model.
#[test]
fn params_set_the_documented_fields() {
    let mut study: FatigueModelKind = "study".parse().expect("known");
    study
        .apply_params("a=0.004, R=0.05,threshold=0.1,c=1,a_trunk=0.002,sof=max")
        .expect("valid");
    let FatigueModelKind::Study(p) = &study else {
        panic!("study expected")
    };
    assert_eq!(p.rate_override, Some(0.004));
    assert_eq!(p.recovery_rate_per_s, 0.05);
    assert_eq!(p.recovery_threshold, 0.1);
    assert_eq!(p.elbow_c, 1.0);
    assert_eq!(p.trunk_rate_per_percent, 0.002);
    assert_eq!(p.sof_reference, SofReference::MaxStrength);

    let mut three: FatigueModelKind = "3cc-r".parse().expect("known");
    three
        .apply_params("F=0.00912,R=0.00094,r=15,LD=12,LR=8,rest=full-rest-only,substep=0.005")
        .expect("valid");
    let FatigueModelKind::ThreeCompartment(p) = &three else {
        panic!("3cc-r expected")
    };
    assert_eq!(p.f_per_s, Some(0.00912));
    assert_eq!(p.r_recovery_per_s, Some(0.00094));
    assert_eq!(p.rest_multiplier, 15.0);
    assert_eq!((p.ld_per_s, p.lr_per_s), (12.0, 8.0));
    assert_eq!(p.rest_variant, RestRecoveryVariant::FullRestOnly);
    assert_eq!(p.max_substep_s, 0.005);

    let mut ma: FatigueModelKind = "ma2009".parse().expect("known");
    ma.apply_params("k=1.5").expect("valid");
    assert_eq!(
        ma,
        FatigueModelKind::Ma2009(Ma2009Params {
            k_per_min: 1.5,
            ..Ma2009Params::default()
        })
    );
}

/// 3CC-r takes F and R from the muscle's joint unless given; `for_joint`
/// fixes them to that joint's published values.
#[test]
fn three_compartment_rates_come_from_joint_unless_overridden() {
    let default = ThreeCompartmentParams::default();
    for joint in JointClass::ALL {
        let m = MuscleFatigueInput::new("m", 100.0, joint, "general");
        assert_eq!(default.rates_for(&m), joint.three_compartment_rates());
        let fixed = ThreeCompartmentParams::for_joint(JointClass::Grip);
        assert_eq!(
            fixed.rates_for(&m),
            JointClass::Grip.three_compartment_rates()
        );
    }
    let elbow = JointClass::Elbow.three_compartment_rates();
    assert_eq!((elbow.f_per_s, elbow.r_per_s), (0.00912, 0.00094));
}

/// Bad parameters are typed errors naming the key (and model): unknown keys,
/// non-numbers, out-of-range values, malformed items, any key for `none`;
/// a refused value leaves the parameters unchanged.
#[test]
fn bad_params_are_typed_errors() {
    let mut three: FatigueModelKind = "3cc-r".parse().expect("known");
    match three.apply_params("F=0.01,foo=2") {
        Err(FatigueError::UnknownParam { model, key, .. }) => {
            assert_eq!((model, key.as_str()), ("3cc-r", "foo"))
        }
        other => panic!("expected UnknownParam, got {other:?}"),
    }
    assert!(
        matches!(three.set_param("R", "fast"), Err(FatigueError::ParamNotANumber { key, .. }) if key == "R")
    );
    assert!(matches!(
        three.set_param("LD", "0"),
        Err(FatigueError::ParamOutOfRange { key: "LD", .. })
    ));
    assert!(matches!(
        three.set_param("rest", "never"),
        Err(FatigueError::UnknownRestVariant(_))
    ));
    let mut study: FatigueModelKind = "study".parse().expect("known");
    assert!(matches!(
        study.set_param("a", "-0.1"),
        Err(FatigueError::ParamOutOfRange { key: "a", .. })
    ));
    assert!(matches!(
        study.set_param("threshold", "1.5"),
        Err(FatigueError::ParamOutOfRange {
            key: "threshold",
            ..
        })
    ));
    assert!(matches!(
        study.set_param("R", "NaN"),
        Err(FatigueError::ParamOutOfRange { key: "R", .. })
    ));
    assert!(matches!(
        study.set_param("k", "1"),
        Err(FatigueError::UnknownParam { model: "study", .. })
    ));
    let mut ma: FatigueModelKind = "ma2009".parse().expect("known");
    assert!(matches!(
        ma.set_param("k", "inf"),
        Err(FatigueError::ParamOutOfRange { key: "k", .. })
    ));
    assert!(matches!(
        FatigueModelKind::None.set_param("c", "1"),
        Err(FatigueError::UnknownParam { model: "none", .. })
    ));
    assert_eq!(
        parse_param_list("F0.1"),
        Err(FatigueError::MalformedParam("F0.1".into()))
    );
    assert_eq!(
        parse_param_list("=3"),
        Err(FatigueError::MalformedParam("=3".into()))
    );
    assert_eq!(parse_param_list(" "), Ok(vec![]));
    let message = FatigueError::UnknownParam {
        model: "3cc-r",
        key: "foo".into(),
        known: ThreeCompartmentParams::KNOWN_KEYS,
    }
    .to_string();
    assert!(
        message.contains("`foo`") && !message.contains('\n'),
        "{message}"
    );
}

/// A deserialised kind with bad values is caught by `validate`.
#[test]
fn validate_catches_bad_deserialised_values() {
    let kind: FatigueModelKind =
        serde_json::from_str(r#"{"model":"3cc-r","rest_multiplier":-1.0}"#)
            .expect("well-formed JSON");
    assert!(matches!(
        kind.validate(),
        Err(FatigueError::ParamOutOfRange { key: "r", .. })
    ));
    assert_eq!(FatigueModelKind::default().validate(), Ok(()));
}

/// The study refuses a muscle whose region has no rate, naming muscle and
/// region; a muscle rate, a run-wide rate or a rate for other regions each
/// make it acceptable. Every model refuses a non-positive F_max.
#[test]
fn study_refuses_muscle_without_a_rate_and_models_refuse_bad_strength() {
    let model = StudyParams::default();
    let leg = MuscleFatigueInput::new("vastus", 900.0, JointClass::Knee, "thigh");
    match model.validate_muscle(&leg) {
        Err(FatigueError::UnknownRegion { muscle, region, .. }) => {
            assert_eq!((muscle.as_str(), region.as_str()), ("vastus", "thigh"))
        }
        other => panic!("expected UnknownRegion, got {other:?}"),
    }
    let own = MuscleFatigueInput {
        rate_per_percent: Some(0.003),
        ..leg.clone()
    };
    assert_eq!(model.validate_muscle(&own), Ok(()));
    let run_wide = StudyParams {
        rate_override: Some(0.003),
        ..StudyParams::default()
    };
    assert_eq!(run_wide.validate_muscle(&leg), Ok(()));
    let others = StudyParams {
        other_rate_per_percent: Some(0.003),
        ..StudyParams::default()
    };
    assert_eq!(others.validate_muscle(&leg), Ok(()));
    assert!(matches!(
        drive_constant_target(&model, &leg, 0.5, 10.0, 0.1),
        Err(FatigueError::UnknownRegion { .. })
    ));

    let weak = MuscleFatigueInput {
        f_max_n: 0.0,
        ..biceps()
    };
    for name in FatigueModelKind::NAMES {
        let kind: FatigueModelKind = name.parse().expect("known");
        assert!(
            matches!(
                kind.validate_muscle(&weak),
                Err(FatigueError::BadMaxForce { .. })
            ),
            "{name}"
        );
    }
    let negative_rate = MuscleFatigueInput {
        rate_per_percent: Some(-1.0),
        ..biceps()
    };
    assert!(matches!(
        model.validate_muscle(&negative_rate),
        Err(FatigueError::BadMuscleRate { .. })
    ));
}

/// The driver refuses a NaN or negative target, a negative duration, a zero
/// or NaN step and a run with more steps than it may store, with typed errors.
#[test]
fn driver_refuses_bad_inputs() {
    let model = FatigueModelKind::None;
    let m = biceps();
    let refused = |target: f64, duration_s: f64, dt_s: f64| {
        drive_constant_target(&model, &m, target, duration_s, dt_s)
    };
    assert!(matches!(
        refused(f64::NAN, 1.0, 0.1),
        Err(FatigueError::BadDriveInput { what: "target", .. })
    ));
    assert!(matches!(
        refused(-0.1, 1.0, 0.1),
        Err(FatigueError::BadDriveInput { what: "target", .. })
    ));
    assert!(matches!(
        refused(0.5, -1.0, 0.1),
        Err(FatigueError::BadDriveInput {
            what: "duration_s",
            ..
        })
    ));
    assert!(matches!(
        refused(0.5, 1.0, 0.0),
        Err(FatigueError::BadDriveInput { what: "dt_s", .. })
    ));
    assert!(matches!(
        refused(0.5, 1.0, f64::NAN),
        Err(FatigueError::BadDriveInput { what: "dt_s", .. })
    ));
    let too_long = MAX_DRIVE_STEPS as f64 * 2.0;
    assert!(matches!(
        refused(0.5, too_long, 1.0),
        Err(FatigueError::TooManySteps { .. })
    ));
    let run = refused(0.5, 1.0, 0.3).expect("valid run");
    assert_eq!(
        run.samples.len(),
        5,
        "1 s at 0.3 s takes 4 steps (rounded up)"
    );
    let exact = refused(0.5, 92.0, 0.01).expect("valid run");
    assert_eq!(
        exact.samples.len(),
        9201,
        "92 s at 0.01 s is 9200 steps despite rounding"
    );
}

/// A step of zero, negative, NaN or infinite length leaves the state as it was.
#[test]
fn unusable_step_leaves_state_unchanged() {
    let m = biceps();
    for name in FatigueModelKind::NAMES {
        let kind: FatigueModelKind = name.parse().expect("known");
        let fresh = kind.initial_state(&m);
        for dt_s in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let mut state = fresh.clone();
            kind.step(&m, &mut state, 200.0, dt_s);
            assert_eq!(state, fresh, "{name} dt {dt_s}");
        }
    }
}
