//! Property-based fuzzing with a fixed budget of the three parsers that read anyone's bytes:
//! modelDescription.xml, the SSP .ssd and the serialized FMU state. Each starts from a corpus of
//! valid inputs kept in the repository (`modelDescription/*.xml`, `examples/*.ssd`, a state
//! serialized here) and mutates it (byte changes, cuts, insertions); a parser must return an
//! error or a value, never panic. `PROPTEST_CASES` sets the budget per target (default 256).

use proptest::prelude::*;
use std::path::Path;
use uvlm_fmu::fmi::export::fmu_state::{self, LayerState, Snapshot};
use uvlm_fmu::fmi::export::phase::Phase;
use uvlm_fmu::fmi::import::description::ModelDescription;
use uvlm_fmu::fmi::model::Model;
use uvlm_fmu::master::{ssp, CoSimUnit, ModelUnit};
use uvlm_fmu::models::{pitch_plunge::PitchPlungeModel, uvlm_aero::UvlmAero, DynModel};

fn corpus(path: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap()
}

/// One edit of a byte string: overwrite, delete a range, insert bytes, or cut the end.
#[derive(Debug, Clone)]
enum Edit {
    Set(usize, u8),
    Delete(usize, usize),
    Insert(usize, Vec<u8>),
    Truncate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    let syntax = prop::sample::select(b"<>/=\"'&;!?[] \n\x00\xff".to_vec());
    prop_oneof![
        (any::<usize>(), prop_oneof![any::<u8>(), syntax.clone()])
            .prop_map(|(i, b)| Edit::Set(i, b)),
        (any::<usize>(), 1usize..64).prop_map(|(i, n)| Edit::Delete(i, n)),
        (
            any::<usize>(),
            prop::collection::vec(prop_oneof![any::<u8>(), syntax], 1..16)
        )
            .prop_map(|(i, b)| Edit::Insert(i, b)),
        any::<usize>().prop_map(Edit::Truncate),
    ]
}

fn apply(mut bytes: Vec<u8>, edits: &[Edit]) -> Vec<u8> {
    for e in edits {
        let n = bytes.len().max(1);
        match e {
            Edit::Set(i, b) if !bytes.is_empty() => bytes[i % n] = *b,
            Edit::Delete(i, k) if !bytes.is_empty() => {
                let start = i % n;
                let end = (start + k).min(bytes.len());
                bytes.drain(start..end);
            }
            Edit::Insert(i, b) => {
                let at = i % (bytes.len() + 1);
                bytes.splice(at..at, b.iter().copied());
            }
            Edit::Truncate(i) => bytes.truncate(i % n),
            _ => {}
        }
    }
    bytes
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    prop::collection::vec(edit(), 1..6)
}

/// The in-process unit of a shipped model, by the component names of the example systems.
fn open_unit(spec: &ssp::ComponentSpec) -> Result<Box<dyn CoSimUnit>, String> {
    let unit = match spec.name.as_str() {
        "structure" => ModelUnit::new::<PitchPlungeModel>(&spec.name, None),
        "aero" => ModelUnit::new::<UvlmAero>(&spec.name, None),
        other => return Err(format!("no model for component {other}")),
    };
    unit.map(|u| Box::new(u) as Box<dyn CoSimUnit>)
        .map_err(|e| e.to_string())
}

fn serialized_state() -> (Vec<u8>, Box<dyn DynModel>) {
    let mut model = UvlmAero::instantiate(None).unwrap();
    Model::set_string(&mut model, 3, "prescribed").unwrap();
    Model::initialize(&mut model, 0.0).unwrap();
    Model::do_step(&mut model, 0.0, 0.025).unwrap();
    let boxed: Box<dyn DynModel> = Box::new(model);
    let layer = LayerState {
        phase: Phase::StepComplete,
        time: 0.025,
        start_time: 0.0,
        stop_time: None,
    };
    let snapshot = Snapshot::new(uvlm_fmu::models::uvlm_aero::GUID, layer, boxed.clone_box());
    (fmu_state::serialize(&snapshot).unwrap(), boxed)
}

proptest! {
    #[test]
    fn model_description_parser_never_panics(edits in edits(), seed in 0usize..3) {
        let file = ["modelDescription/UvlmAero.xml", "modelDescription/PitchPlunge.xml", "modelDescription/ModalWing.xml"][seed];
        let bytes = apply(corpus(file), &edits);
        let text = String::from_utf8_lossy(&bytes);
        let _ = ModelDescription::parse(&text, "fuzzed.xml");
    }

    #[test]
    fn ssp_parser_never_panics(edits in edits()) {
        let bytes = apply(corpus("examples/rigid_wing_flutter.ssd"), &edits);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("fuzzed.ssd");
        std::fs::write(&path, bytes).unwrap();
        let _ = ssp::load(&path, &mut open_unit);
    }

    #[test]
    fn state_deserializer_refuses_every_damaged_state(edits in edits()) {
        let (good, template) = serialized_state();
        let bad = apply(good.clone(), &edits);
        let decoded = fmu_state::deserialize(&bad, uvlm_fmu::models::uvlm_aero::GUID, template.as_ref());
        prop_assert_eq!(decoded.is_ok(), bad == good);
    }
}
