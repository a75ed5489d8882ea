//! The boundary kinds come from one registry (`demwave::boundary::KINDS`):
//! the checker reads each kind's fields through it and the compiler adds
//! each kind's stages through it. These tests hold every registered kind to
//! that: it checks, compiles, and names itself, and the checker's messages
//! list the registry's kinds and fields, not a list of their own.

mod common;

use demwave::boundary::{kind_named, KINDS, READERS};

/// A bonded lattice, fixed at the bottom, its right side of `kind` (with
/// the fields a kind requires).
fn scene(kind: &str) -> String {
    let required = match kind {
        "viscous_spring" => "L = 10 m",
        "absorbing_layer" => "width = 2 m",
        _ => "",
    };
    format!(
        "material rock {{ density = 2500 kg/m3  E_c = 1.25e9 Pa  bond {{ E_b = 1.25e9 Pa }} }}\n\
         pack ground {{ pattern = A  box = (0, 0, 20, 10)  radius = 0.5 m }}\n\
         boundary bottom {{ kind = fixed }}\n\
         boundary right {{ kind = {kind}  {required} }}\n\
         run {{ duration = 0.002 s }}\n"
    )
}

#[test]
fn every_registered_kind_checks_compiles_and_names_itself() {
    let names: Vec<&str> = KINDS.iter().map(|k| k.name()).collect();
    let readers: Vec<&str> = READERS.iter().map(|k| k.name()).collect();
    assert_eq!(names, readers, "the compiler's and the checker's lists of kinds");
    for (k, name) in names.iter().enumerate() {
        assert!(!names[..k].contains(name), "kind `{name}` is registered twice");
        let s = demwave::check_scene("kinds.dem", &scene(name), Vec::<String>::new()).unwrap_or_else(|e| panic!("kind {name}: {e}"));
        let right = s.boundaries.iter().find(|b| b.side == demwave::scene::Side::Right).expect("the right side");
        // The compiler finds a side's kind by the name its spec gives.
        assert_eq!(right.kind.name(), *name, "the spec the `{name}` reader makes names another kind");
        assert!(kind_named(name).is_some());
        let c = demwave::compile_unmeasured(&s).unwrap_or_else(|d| panic!("kind {name}: {}", d.message));
        let said = c.plan.folded.iter().any(|l| l.contains("boundary right"))
            || c.plan.stages.iter().any(|st| st.name().contains("right") || st.detail().contains("right"));
        assert!(said || right.kind.has_dashpots(), "kind {name}: the plan says nothing of the right side");
    }
}

#[test]
fn an_unknown_kind_is_told_the_registered_kinds() {
    let e = demwave::check_scene("kinds.dem", &scene("viscus"), Vec::<String>::new()).unwrap_err();
    assert!(e.contains("kinds.dem:4:"), "{e}");
    assert!(e.contains("viscous"), "the nearest kind: {e}");
    for k in READERS {
        assert!(e.contains(k.name()), "kind `{}` missing from the message: {e}", k.name());
    }
}

#[test]
fn a_kind_s_fields_are_every_block_s_but_read_by_its_kind_only() {
    // `width` is the absorbing layer's: a viscous side evaluates and
    // leaves it (so `--set` can switch the kind), a bad value is still an error.
    let with = |extra: &str| scene("viscous").replace("kind = viscous", &format!("kind = viscous  {extra}"));
    demwave::check_scene("kinds.dem", &with("width = 2 m"), Vec::<String>::new()).expect("another kind's field is allowed");
    let e = demwave::check_scene("kinds.dem", &with("width = 2 m + 1 s"), Vec::<String>::new()).unwrap_err();
    assert!(e.contains("kinds.dem:4:"), "{e}");
    let e = demwave::check_scene("kinds.dem", &with("widht = 2 m"), Vec::<String>::new()).unwrap_err();
    assert!(e.contains("unknown field `widht`") && e.contains("width"), "{e}");
    // An input wave on a kind that takes none names the kinds that do.
    let e = demwave::check_scene(
        "kinds.dem",
        &scene("fixed")
            .replace("boundary right { kind = fixed", "wave w = raised_cosine(0.01 m/s, 5 ms)\nboundary right { kind = fixed  input = w"),
        Vec::<String>::new(),
    )
    .unwrap_err();
    let takers: Vec<&str> = READERS.iter().filter(|k| k.takes_input()).map(|k| k.name()).collect();
    assert!(takers.iter().all(|k| e.contains(k)), "{e}");
}
