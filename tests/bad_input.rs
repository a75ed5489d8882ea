//! Bad input must end with exit code 2 and a diagnostic that points at the
//! offending text (`scene.dem:LINE:COL:`), says what is wrong and, for a
//! misspelt name, suggests the right one. Never a panic.
//!
//! Each case writes a tiny scene into its own folder under the system temp
//! folder and runs the `demwave` binary there, so messages name `scene.dem`.

use std::path::PathBuf;
use std::process::{Command, Output};

const SCENE: &str = "scene.dem";

/// A valid scene that checks in milliseconds; the cases below break it in
/// one place each.
const BASE: &str = "\
material rock {
  density = 2500 kg/m3
  E_c     = 1e9 Pa
}
pack ground {
  pattern = A
  box     = (0, 0, 10, 2)
  radius  = 0.25
}
run {
  duration = 0.01 s
}
";

/// One case: a fresh folder holding `scene.dem` (and any table files).
struct Case {
    dir: PathBuf,
    text: String,
}

impl Case {
    fn new(name: &str, text: &str) -> Case {
        let dir = std::env::temp_dir().join(format!("demwave-bad-input-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(SCENE), text).unwrap();
        Case { dir, text: text.to_string() }
    }

    fn file(self, name: &str, text: &str) -> Case {
        std::fs::write(self.dir.join(name), text).unwrap();
        self
    }

    fn demwave(&self, args: &[&str]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_demwave")).args(args).current_dir(&self.dir).output().expect("run demwave")
    }

    /// `demwave check scene.dem [extra...]`
    fn check(&self, extra: &[&str]) -> Outcome<'_> {
        let mut args = vec!["check", SCENE];
        args.extend_from_slice(extra);
        Outcome { case: self, out: self.demwave(&args) }
    }

    /// `demwave run --quiet --out <dir>/out scene.dem`: errors found while
    /// building the model.
    fn run(&self) -> Outcome<'_> {
        let out = self.dir.join("out");
        let out = out.to_str().unwrap();
        Outcome { case: self, out: self.demwave(&["run", "--quiet", "--out", out, SCENE]) }
    }

    /// `scene.dem:LINE:COL:` of `needle`, which must occur once in the scene.
    fn at(&self, needle: &str) -> String {
        assert_eq!(self.text.matches(needle).count(), 1, "`{needle}` must occur once in the scene");
        self.nth(needle, 1)
    }

    /// `scene.dem:LINE:COL:` of the `n`-th (1-based) occurrence of `needle`.
    fn nth(&self, needle: &str, n: usize) -> String {
        let offset = self.text.match_indices(needle).nth(n - 1).unwrap_or_else(|| panic!("no occurrence {n} of `{needle}`")).0;
        location(&self.text, offset)
    }

    /// `scene.dem:LINE:COL:` of `needle` inside the only occurrence of `context`.
    fn within(&self, context: &str, needle: &str) -> String {
        assert_eq!(self.text.matches(context).count(), 1, "`{context}` must occur once in the scene");
        let offset = self.text.find(context).unwrap() + context.find(needle).expect("needle inside its context");
        location(&self.text, offset)
    }
}

/// 1-based line and column (in characters) of a byte offset.
fn location(text: &str, offset: usize) -> String {
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().unwrap().chars().count() + 1;
    format!("{SCENE}:{line}:{col}:")
}

struct Outcome<'a> {
    case: &'a Case,
    out: Output,
}

impl Outcome<'_> {
    fn stderr(&self) -> String {
        String::from_utf8_lossy(&self.out.stderr).into_owned()
    }

    /// Exit code 2, no panic, and every fragment in stderr.
    fn fails_with(self, fragments: &[&str]) {
        let stderr = self.stderr();
        let stdout = String::from_utf8_lossy(&self.out.stdout);
        assert!(!stderr.contains("panicked"), "demwave panicked:\n{stderr}");
        assert_eq!(self.out.status.code(), Some(2), "expected exit code 2\nstdout:\n{stdout}\nstderr:\n{stderr}");
        for f in fragments {
            assert!(stderr.contains(f), "stderr lacks `{f}`:\n{stderr}");
        }
        let _ = std::fs::remove_dir_all(&self.case.dir);
    }
}

/// `BASE` with lines appended.
fn base_with(extra: &str) -> String {
    format!("{BASE}{extra}")
}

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
fn free_field_with_a_static_stage() {
    let c = Case::new("free-field-static", &base_with("boundary right { kind = free_field }\nstatic { steps = 100 }\n"));
    c.check(&[]).fails_with(&[&c.at("static"), "a static stage with free-field boundaries is not supported"]);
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

// ---- units and numbers --------------------------------------------------------

#[test]
fn velocity_given_for_a_length() {
    let c = Case::new("radius-velocity", &BASE.replace("radius  = 0.25", "radius = 3 m/s"));
    c.check(&[]).fails_with(&[&c.at("3 m/s"), "unit mismatch: `radius` is a length (m), but this is a velocity (m/s)"]);
}

#[test]
fn length_given_for_a_duration() {
    let c = Case::new("duration-length", &BASE.replace("duration = 0.01 s", "duration = 5 m"));
    c.check(&[]).fails_with(&[&c.at("5 m"), "unit mismatch: `duration` is a time (s), but this is a length (m)"]);
}

#[test]
fn unknown_unit() {
    let c = Case::new("parsec", &BASE.replace("duration = 0.01 s", "duration = 5 parsec"));
    c.check(&[]).fails_with(&[&c.at("parsec"), "unknown unit `parsec`", "units: m, km"]);
}

#[test]
fn misspelt_unit() {
    let c = Case::new("sec", &BASE.replace("duration = 0.01 s", "duration = 0.01 sec"));
    c.check(&[]).fails_with(&[&c.at("sec"), "unknown unit `sec`", "did you mean `s`?"]);
}

#[test]
fn non_ascii_unit_column_counts_characters() {
    let c = Case::new("micro", &format!("param gap = 5 µm\n{BASE}"));
    c.check(&[]).fails_with(&["scene.dem:1:15:", &c.at("µm"), "unknown unit `µm`", "did you mean `m`?"]);
}

#[test]
fn adding_incompatible_units() {
    let c = Case::new("add-units", &format!("param x = 1 m + 2 s\n{BASE}"));
    c.check(&[]).fails_with(&[&c.at("1 m + 2 s"), "cannot add length (m) and time (s)"]);
}

#[test]
fn nan_in_the_file() {
    let c = Case::new("nan", &BASE.replace("radius  = 0.25", "radius = NaN"));
    c.check(&[]).fails_with(&[&c.at("NaN"), "NaN and infinity are not allowed"]);
}

#[test]
fn inf_in_the_file() {
    let c = Case::new("inf", &format!("param big = inf\n{BASE}"));
    c.check(&[]).fails_with(&[&c.at("inf"), "NaN and infinity are not allowed"]);
}

#[test]
fn number_too_large_for_a_double() {
    let c = Case::new("1e400", &BASE.replace("E_c     = 1e9 Pa", "E_c = 1e400 Pa"));
    c.check(&[]).fails_with(&[&c.at("1e400"), "number is not finite"]);
}

#[test]
fn division_by_zero() {
    let c = Case::new("div-zero", &format!("param zero = 0\n{}", BASE.replace("radius  = 0.25", "radius = 1 m / zero")));
    c.check(&[]).fails_with(&[&c.at("1 m / zero"), "division by zero"]);
}

// ---- tables -------------------------------------------------------------------

#[test]
fn unreadable_table_file() {
    let c = Case::new("table-missing", &base_with("wave w = table(\"missing.csv\")\ndrive left { x = w }\n"));
    c.check(&[]).fails_with(&[&c.at("\"missing.csv\""), "table `missing.csv`: cannot read"]);
}

#[test]
fn table_with_a_non_numeric_row() {
    let c = Case::new("table-text", &base_with("wave w = table(\"in.csv\")\n")).file("in.csv", "t,v\n0,0\n0.001,abc\n");
    c.check(&[]).fails_with(&[&c.at("\"in.csv\""), "table `in.csv`: line 3: `0.001,abc` is not two numbers"]);
}

#[test]
fn table_with_decreasing_time() {
    let c = Case::new("table-decreasing", &base_with("wave w = table(\"in.csv\")\n")).file("in.csv", "0,0\n0.002,1\n0.001,2\n");
    c.check(&[]).fails_with(&[&c.at("\"in.csv\""), "table `in.csv`: line 3: time must increase"]);
}

#[test]
fn table_with_three_columns() {
    let c = Case::new("table-3-columns", &base_with("wave w = table(\"in.csv\")\n")).file("in.csv", "0,0,1\n0.002,1,2\n");
    c.check(&[]).fails_with(&[&c.at("\"in.csv\""), "line 1: expected 2 columns (t, value), found 3"]);
}

// ---- whole file -----------------------------------------------------------------

#[test]
fn empty_file() {
    let c = Case::new("empty", "");
    c.check(&[]).fails_with(&["scene.dem: the scene file is empty"]);
}

#[test]
fn file_of_only_comments() {
    let c = Case::new("comments", "# a scene\n# still to be written\n");
    c.check(&[]).fails_with(&["scene.dem: the scene file holds only comments"]);
}

#[test]
fn missing_scene_file() {
    let c = Case::new("no-file", BASE);
    let out = c.demwave(&["check", "nowhere.dem"]);
    Outcome { case: &c, out }.fails_with(&["nowhere.dem: cannot read the scene file"]);
}

// ---- syntax -------------------------------------------------------------------

#[test]
fn missing_closing_brace() {
    let c = Case::new("no-brace", &BASE.replacen("1e9 Pa\n}\n", "1e9 Pa\n", 1));
    c.check(&[]).fails_with(&[&c.at("pack"), "expected `}` to close the block before `pack`"]);
}

#[test]
fn missing_closing_brace_at_end_of_file() {
    let text = BASE.trim_end().trim_end_matches('}');
    let c = Case::new("no-brace-eof", text);
    c.check(&[]).fails_with(&[&location(text, text.len()), "expected `}`", "found end of file"]);
}

#[test]
fn missing_equals_in_a_field() {
    let c = Case::new("no-equals", &BASE.replace("density = 2500 kg/m3", "density 2500 kg/m3"));
    c.check(&[]).fails_with(&[&c.at("2500"), "expected `=` or `{`, found `2500`"]);
}

#[test]
fn missing_equals_in_a_param() {
    let c = Case::new("no-equals-param", &format!("param height 2 m\n{BASE}"));
    c.check(&[]).fails_with(&[&c.within("height 2", "2"), "expected `=`, found `2`"]);
}

#[test]
fn missing_closing_parenthesis() {
    let c = Case::new("no-paren", &BASE.replace("(0, 0, 10, 2)", "(0, 0, 10, 2"));
    c.check(&[]).fails_with(&[&c.at("radius"), "expected `)` or `,`"]);
}

#[test]
fn unterminated_string() {
    let c = Case::new("no-quote", &base_with("wave w = table(\"in.csv)\n"));
    c.check(&[]).fails_with(&[&c.at("\"in.csv"), "no closing `\"`"]);
}

// ---- --set --------------------------------------------------------------------

fn with_params() -> String {
    format!("param height = 2 m\n{}", BASE.replace("(0, 0, 10, 2)", "(0, 0, 10, height)"))
}

#[test]
fn set_unknown_param() {
    let c = Case::new("set-unknown", &with_params());
    c.check(&["--set", "heigth=3"]).fails_with(&["--set heigth: the scene has no param `heigth`", "did you mean `height`?"]);
}

#[test]
fn set_with_a_unit_mismatch() {
    let c = Case::new("set-unit", &with_params());
    c.check(&["--set", "height=3 s"]).fails_with(&["--set height=3 s: unit mismatch: the param is a length (m), the value a time (s)"]);
}

#[test]
fn set_without_equals() {
    let c = Case::new("set-no-equals", &with_params());
    c.check(&["--set", "height"]).fails_with(&["--set expects NAME=VALUE, got `height`"]);
}

#[test]
fn set_with_an_unreadable_value() {
    let c = Case::new("set-unreadable", &with_params());
    c.check(&["--set", "height=3 +"]).fails_with(&["--set height=3 +: cannot read `3 +` as a value"]);
}

#[test]
fn set_a_word_for_a_number() {
    let c = Case::new("set-word", &with_params());
    c.check(&["--set", "height=tall"]).fails_with(&["--set height=tall: this param takes a number"]);
}

#[test]
fn negative_skin() {
    let c = Case::new("negative-skin", &BASE.replace("duration = 0.01 s", "duration = 0.01 s\n  skin = -0.1 m"));
    c.check(&[]).fails_with(&[&c.at("-0.1 m"), "`skin` must be zero or positive, got -0.1"]);
}

#[test]
fn byte_order_mark_does_not_shift_columns() {
    let c = Case::new("bom", &format!("\u{feff}{}", BASE.replacen("material", "materl", 1)));
    c.check(&[]).fails_with(&["scene.dem:1:1:", "unknown keyword `materl`", "did you mean `material`?"]);
}

/// Output into a pipe nobody reads (`demwave plan scene.dem | head -1`):
/// the program ends as a Unix tool does, by SIGPIPE, not in a panic.
#[cfg(unix)]
#[test]
fn a_closed_stdout_ends_quietly() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let scene = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scripts/paper/tunnel.dem");
    let mut child = Command::new(env!("CARGO_BIN_EXE_demwave"))
        .args(["plan", scene.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run demwave");
    drop(child.stdout.take()); // the reader goes away before anything is written
    let out = child.wait_with_output().expect("wait for demwave");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
    assert_eq!(out.status.signal(), Some(13), "status {:?}, stderr: {stderr}", out.status);
}
