//! Bad input must end with exit code 2 and a diagnostic that points at the
//! offending text (`scene.dem:LINE:COL:`), says what is wrong and, for a
//! misspelt name, suggests the right one. Never a panic. This file: names,
//! missing and duplicate items, ranges, what the build finds, periodic
//! packs; `bad_input_syntax.rs`: units and numbers, tables, the file as a
//! whole, syntax and `--set`. The harness is `common/bad_input.rs`.

mod common;

use common::bad_input::*;

#[test]
fn the_base_scene_is_valid() {
    let c = Case::new("base", BASE);
    let out = c.check(&[]);
    assert_eq!(out.out.status.code(), Some(0), "{}", out.stderr());
    let out = c.run();
    assert_eq!(out.out.status.code(), Some(0), "{}", out.stderr());
    let _ = std::fs::remove_dir_all(&c.dir);
}

// ---- names ------------------------------------------------------------------

#[test]
fn misspelt_top_level_keyword() {
    let c = Case::new("materal", &BASE.replacen("material", "materal", 1));
    c.check(&[]).fails_with(&[&c.at("materal"), "unknown keyword `materal`", "did you mean `material`?"]);
}

#[test]
fn misspelt_keyword_after_another_statement() {
    let c = Case::new("materl-second", &format!("param r = 0.25 m\n{}", BASE.replacen("material", "materl", 1)));
    c.check(&[]).fails_with(&[&c.at("materl"), "unknown keyword `materl`", "did you mean `material`?"]);
}

#[test]
fn misspelt_required_field() {
    let c = Case::new("radus", &BASE.replace("radius  = 0.25", "radus = 0.25"));
    c.check(&[]).fails_with(&[&c.at("radus"), "unknown field `radus` in pack `ground`", "did you mean `radius`?"]);
}

#[test]
fn misspelt_optional_field() {
    let c = Case::new("dampin", &BASE.replace("duration = 0.01 s", "duration = 0.01 s\n  dampin = 0.1"));
    c.check(&[]).fails_with(&[&c.at("dampin"), "unknown field `dampin` in the run block", "did you mean `damping`?"]);
}

#[test]
fn unknown_field_lists_the_known_ones() {
    let c = Case::new("colour", &BASE.replace("E_c     = 1e9 Pa", "E_c = 1e9 Pa\n  colour = 3"));
    c.check(&[]).fails_with(&[&c.at("colour"), "unknown field `colour` in material `rock`", "fields of material `rock`: density"]);
}

#[test]
fn unknown_material_name() {
    let c = Case::new("rok", &BASE.replace("pattern = A", "material = rok\n  pattern = A"));
    c.check(&[]).fails_with(&[&c.at("rok\n"), "unknown material `rok`", "did you mean `rock`?"]);
}

#[test]
fn unknown_group_name_in_fix() {
    let c = Case::new("lefft", &base_with("fix lefft x\n"));
    c.check(&[]).fails_with(&[&c.at("lefft"), "unknown group `lefft`", "did you mean `left`?"]);
}

#[test]
fn unknown_group_name_in_monitor() {
    let c = Case::new("bottm", &base_with("monitor base { group = bottm  record = vy }\n"));
    c.check(&[]).fails_with(&[&c.at("bottm"), "unknown group `bottm`", "did you mean `bottom`?"]);
}

#[test]
fn unknown_wave_name() {
    let c = Case::new("puls", &base_with("wave pulse = raised_cosine(0.1 m/s, 5 ms)\ndrive left { x = puls }\n"));
    c.check(&[]).fails_with(&[&c.at("puls }"), "unknown wave `puls`", "did you mean `pulse`?"]);
}

#[test]
fn unknown_side_of_a_boundary() {
    let c = Case::new("rigth", &base_with("boundary rigth { kind = viscous }\n"));
    c.check(&[]).fails_with(&[&c.at("rigth"), "unknown side `rigth`", "did you mean `right`?"]);
}

#[test]
fn unknown_pattern_letter() {
    let c = Case::new("pattern-d", &BASE.replace("pattern = A", "pattern = D"));
    c.check(&[]).fails_with(&[&c.within("pattern = D", "D"), "`D` is not a valid pattern; expected one of A, B, C"]);
}

#[test]
fn unknown_boundary_kind() {
    let c = Case::new("viscus", &base_with("boundary right { kind = viscus }\n"));
    c.check(&[]).fails_with(&[&c.at("viscus"), "`viscus` is not a valid boundary kind", "did you mean `viscous`?"]);
}

#[test]
fn free_field_on_the_base() {
    let c = Case::new("free-field-bottom", &base_with("boundary bottom { kind = free_field }\n"));
    c.check(&[]).fails_with(&[&c.at("free_field"), "a free_field boundary is a left or right side", "not the bottom side"]);
}

#[test]
fn gravity_without_a_static_stage() {
    let c = Case::new("gravity-no-static", &base_with("gravity = (0, -9.81 m/s2)\n"));
    c.check(&[]).fails_with(&[&c.at("gravity"), "gravity without a static stage", "write `static = none` if the sag is wanted"]);
    let ok = Case::new("gravity-static-none", &base_with("gravity = (0, -9.81 m/s2)\nstatic = none\n"));
    ok.check(&[]).succeeds();
    let both = Case::new("gravity-both", &base_with("gravity = (0, -9.81 m/s2)\nstatic = none\nstatic { steps = 100 }\n"));
    both.check(&[]).fails_with(&[&both.at("static {"), "a static block, but `static = none` at"]);
    let other = Case::new("static-other", &base_with("static = some\n"));
    other.check(&[]).fails_with(&[&other.at("static = some"), "`static = none` is the only setting of `static`"]);
}

#[test]
fn free_field_with_two_packs() {
    let scene = base_with("pack more { pattern = A  box = (10, 0, 20, 2)  radius = 0.25 }\nboundary left { kind = free_field }\n");
    let c = Case::new("free-field-two-packs", &scene);
    c.check(&[]).fails_with(&[&c.at("boundary left"), "builds its column from the model's pack: the scene must have one pack"]);
}

#[test]
fn free_field_takes_no_incident_wave() {
    let scene = base_with("wave w = raised_cosine(0.5, 0.1)\nboundary left { kind = free_field  input = w }\n");
    let c = Case::new("free-field-input", &scene);
    c.check(&[]).fails_with(&[&c.at("boundary left"), "only a viscous or viscous_spring boundary takes an incident wave"]);
}

#[test]
fn viscous_spring_without_its_distance() {
    let c = Case::new("viscous-spring-no-l", &base_with("boundary right { kind = viscous_spring }\n"));
    c.check(&[]).fails_with(&[&c.at("boundary right"), "boundary `right` is missing the required field `L`"]);
}

#[test]
fn viscous_spring_negative_distance() {
    let c = Case::new("viscous-spring-neg-l", &base_with("boundary right { kind = viscous_spring  L = -3 m }\n"));
    c.check(&[]).fails_with(&[&c.at("-3 m"), "`L` must be positive, got -3"]);
}

#[test]
fn unknown_monitor_quantity() {
    let c = Case::new("vz", &base_with("monitor m { at = (5, 1)  record = vx, vz }\n"));
    c.check(&[]).fails_with(&[&c.at("vz"), "`vz` is not a valid monitor quantity", "did you mean `vx`?"]);
}

// ---- missing and duplicate ----------------------------------------------------

#[test]
fn missing_e_c() {
    let c = Case::new("no-e-c", &BASE.replace("  E_c     = 1e9 Pa\n", ""));
    c.check(&[]).fails_with(&[&c.at("material"), "material `rock` is missing the required field `E_c`"]);
}

#[test]
fn missing_box() {
    let c = Case::new("no-box", &BASE.replace("  box     = (0, 0, 10, 2)\n", ""));
    c.check(&[]).fails_with(&[&c.at("pack"), "pack `ground` is missing the required field `box`"]);
}

#[test]
fn missing_duration() {
    let c = Case::new("no-duration", &BASE.replace("duration = 0.01 s", "dt = auto"));
    c.check(&[]).fails_with(&[&c.at("run"), "the run block is missing the required field `duration`"]);
}

#[test]
fn a_param_used_above_its_declaration_says_where_it_is_declared() {
    let c = Case::new("param-order", &format!("param d = 2 * r\nparam r = 0.25 m\n{BASE}"));
    c.check(&[]).fails_with(&[
        &c.within("2 * r", "r"),
        "param `r` is declared further down; a param's value can use only the params above it",
        &format!("note: {}", c.within("param r = 0.25 m", "r =")),
        "declared here",
        "help: move `param r` above this line",
    ]);
}

#[test]
fn duplicate_param() {
    let c = Case::new("dup-param", &format!("param r = 0.25 m\nparam r = 0.3 m\n{BASE}"));
    c.check(&[]).fails_with(&[&c.within("param r = 0.3", "r ="), "param `r` is declared twice"]);
}

#[test]
fn duplicate_material() {
    let c = Case::new("dup-material", &base_with("material rock { density = 2000  E_c = 1e9 }\n"));
    c.check(&[]).fails_with(&[&c.nth("rock", 2), "material `rock` is declared twice"]);
}

#[test]
fn duplicate_monitor() {
    let c = Case::new("dup-monitor", &base_with("monitor m { at = (1, 1)  record = vx }\nmonitor m { at = (2, 1)  record = vx }\n"));
    c.check(&[]).fails_with(&[&c.within("monitor m { at = (2", "m {"), "monitor `m` is declared twice"]);
}

#[test]
fn duplicate_group() {
    let c = Case::new("dup-group", &base_with("group g = box(0, 0, 1, 1)\ngroup g = box(0, 0, 2, 2)\n"));
    c.check(&[]).fails_with(&[&c.within("group g = box(0, 0, 2", "g ="), "group `g` is declared twice"]);
}

#[test]
fn group_named_like_a_built_in_group() {
    let c = Case::new("dup-builtin-group", &base_with("group left = box(0, 0, 1, 1)\n"));
    c.check(&[]).fails_with(&[&c.at("left"), "group `left` is declared twice"]);
}

#[test]
fn duplicate_wave() {
    let c = Case::new("dup-wave", &base_with("wave w = constant(1)\nwave w = constant(2)\n"));
    c.check(&[]).fails_with(&[&c.within("wave w = constant(2)", "w ="), "wave `w` is declared twice"]);
}

#[test]
fn two_boundary_blocks_on_one_side() {
    let c = Case::new("two-boundaries", &base_with("boundary right { kind = viscous }\nboundary right { kind = free }\n"));
    c.check(&[]).fails_with(&[&c.nth("boundary", 2), "the right side has two boundary blocks"]);
}

// ---- ranges -------------------------------------------------------------------

#[test]
fn negative_radius() {
    let c = Case::new("negative-radius", &BASE.replace("radius  = 0.25", "radius = -0.25"));
    c.check(&[]).fails_with(&[&c.at("-0.25"), "`radius` must be positive, got -0.25"]);
}

#[test]
fn zero_radius() {
    let c = Case::new("zero-radius", &BASE.replace("radius  = 0.25", "radius = 0"));
    c.check(&[]).fails_with(&[&c.within("radius = 0", "0"), "`radius` must be positive, got 0"]);
}

#[test]
fn lambda_below_one() {
    let scene = BASE.replace("pattern = A", "pattern = B\n  r_min = 0.2\n  lambda = 0.5\n  seed = 1").replace("  radius  = 0.25\n", "");
    let c = Case::new("lambda", &scene);
    c.check(&[]).fails_with(&[&c.at("0.5"), "`lambda` (r_max / r_min) must be at least 1, got 0.5"]);
}

#[test]
fn energy_quantity_on_a_point_monitor() {
    let c = Case::new("energy-at-point", &base_with("monitor m { at = (5, 1)  record = vx, kinetic }\n"));
    c.check(&[]).fails_with(&[&c.at("kinetic"), "`kinetic` is a whole-model quantity"]);
}

// ---- found while building the model (exit 2 from `run` too) -------------------

#[test]
fn monitor_outside_the_model() {
    let c = Case::new("monitor-outside", &base_with("monitor far { at = (100, 1)  record = vx }\n"));
    c.run().fails_with(&[&c.at("monitor"), "monitor `far` at (100, 1) is outside the model"]);
    let c = Case::new("monitor-outside-check", &base_with("monitor far { at = (100, 1)  record = vx }\n"));
    c.check(&[]).fails_with(&[&c.at("monitor"), "is outside the model"]);
    // Found while building, from a `--set` value: the note names it; a
    // huge coordinate is printed short.
    let c =
        Case::new("monitor-outside-set", &format!("param probe = 5 m\n{}", base_with("monitor far { at = (probe, 1)  record = vx }\n")));
    c.check(&["--set", "probe=1e300"]).fails_with(&[
        &c.at("monitor far"),
        "monitor `far` at (1e300, 1) is outside the model",
        "  note: command line: `probe` is set here\n       | --set probe=1e300\n",
    ]);
}

#[test]
fn fixed_group_holds_no_disk() {
    let c = Case::new("empty-group", &base_with("group far = box(100, 100, 101, 101)\nfix far x\n"));
    c.run().fails_with(&[&c.at("fix"), "group `far` holds no disk"]);
}

#[test]
fn fixed_dt_above_the_stability_limit() {
    let c = Case::new("dt-too-big", &BASE.replace("duration = 0.01 s", "duration = 0.01 s\n  dt = 1 s"));
    c.run().fails_with(&[&c.at("run"), "is above the stability limit", "force_dt = true"]);
}

// ---- periodic packs -------------------------------------------------------------

#[test]
fn boundary_on_a_periodic_side() {
    let c = Case::new(
        "periodic-boundary",
        &base_with("boundary right { kind = viscous }\n").replace("radius  = 0.25", "radius  = 0.25\n  periodic = x"),
    );
    c.check(&[]).fails_with(&[&c.within("boundary right", "right"), "the model is periodic along x: it has no right boundary"]);
}

#[test]
fn periodic_pbrick_box_not_whole_bricks() {
    let text = BASE
        .replace("pattern = A", "pattern = B  r_min = 0.2  lambda = 1.5  seed = 1  brick = (3, 2)")
        .replace("radius  = 0.25", "periodic = x");
    let c = Case::new("periodic-brick", &text);
    c.check(&[])
        .fails_with(&[&c.within("periodic = x", "x"), "the box (10) must be a whole number of bricks (3 here); e.g. a brick of 3.33"]);
}

#[test]
fn periodic_pack_with_another_pack() {
    let text = base_with("pack more { pattern = A  box = (0, 5, 10, 7)  radius = 0.25 }\n")
        .replace("radius  = 0.25", "radius  = 0.25\n  periodic = y");
    let c = Case::new("periodic-two-packs", &text);
    c.check(&[]).fails_with(&[&c.at("pack more"), "a periodic pack must be the scene's only pack"]);
}

#[test]
fn periodic_lattice_too_short() {
    let c = Case::new(
        "periodic-short",
        &BASE.replace("radius  = 0.25", "radius  = 0.25\n  periodic = y").replace("(0, 0, 10, 2)", "(0, 0, 10, 1)"),
    );
    c.check(&[])
        .fails_with(&[&c.within("periodic = y", "y"), "a lattice periodic along y needs at least 3 disks along it, the box holds 2"]);
}

#[test]
fn periodic_axis_misspelt() {
    let c = Case::new("periodic-axis", &BASE.replace("radius  = 0.25", "radius  = 0.25\n  periodic = z"));
    c.check(&[]).fails_with(&[&c.within("periodic = z", "z"), "expected one of x, y"]);
}

#[test]
fn a_unit_mismatch_names_the_declaration_it_comes_from() {
    let scene = "param cp = 400 m\nmaterial rock { density = 2000 kg/m3  E_c = 2000 kg/m3 * cp^2 }\npack p { box = (0, 0, 10, 2)  radius = 0.25 m }\nrun { duration = 0.01 s }\n";
    let c = Case::new("unit-cause", scene);
    c.check(&[]).fails_with(&[
        &c.at("2000 kg/m3 * cp^2"),
        "unit mismatch: `E_c` is a stress (Pa), but this is a kg m^-1",
        &format!("note: {} its unit comes from this declaration", c.at("400 m")),
    ]);
}

// ---- checkpoint blocks --------------------------------------------------------

#[test]
fn checkpoint_blocks_need_a_positive_time_and_not_too_many() {
    let c = Case::new("ckpt-zero", &base_with("checkpoint { every = 0 s }\n"));
    c.check(&[]).fails_with(&[&c.at("0 s"), "`every` must be a positive time"]);
    let c = Case::new("ckpt-unit", &base_with("checkpoint { every = 2 m }\n"));
    c.check(&[]).fails_with(&[&c.at("2 m"), "time"]);
    let c = Case::new("ckpt-many", &base_with("checkpoint { every = 1e-9 s }\n"));
    c.check(&[]).fails_with(&[&c.at("1e-9 s"), "over the limit of 10000"]);
    let c = Case::new("ckpt-none", &base_with("checkpoint { }\n"));
    c.check(&[]).fails_with(&["needs `every = T`"]);
    let c = Case::new("ckpt-two", &base_with("checkpoint { every = 1 ms }\ncheckpoint { every = 2 ms }\n"));
    c.check(&[]).fails_with(&["only one checkpoint block is allowed"]);
}
