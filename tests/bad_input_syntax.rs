//! Bad input, continued (`bad_input.rs` says what is checked): units and
//! numbers, tables, the file as a whole, syntax and `--set`.

mod common;

use std::path::PathBuf;
use std::process::Command;

use common::bad_input::*;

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

#[test]
fn set_errors_point_at_the_command_line_and_a_unit_given_there_is_named_at_its_use() {
    let c = Case::new("set-caret", &with_params());
    c.check(&["--set", "height=3 +"]).fails_with(&["  command line | --set height=3 +\n               |              ^^^\n"]);
    let c = Case::new("set-caret-name", &with_params());
    c.check(&["--set", "heigth=3"])
        .fails_with(&["  command line | --set heigth=3\n               |       ^^^^^^\n", "did you mean `height`?"]);
    // A pure-number param given a unit on the command line: the mismatch
    // is found at the use, and the note points at the --set value.
    let text = format!("param mult = 1\n{}", BASE.replacen("E_c     = 1e9 Pa", "E_c     = 1e9 Pa\n  kappa   = mult", 1));
    let c = Case::new("set-cause", &text);
    c.check(&["--set", "mult=2 m"]).fails_with(&[
        &c.within("kappa   = mult", "mult"),
        "unit mismatch",
        "  note: command line: its unit comes from this --set value\n       | --set mult=2 m\n       |            ^^^\n",
    ]);
}

#[test]
fn a_value_set_on_the_command_line_is_named_where_it_fails_even_through_other_params() {
    // Directly: a word param used as a field's value.
    let text = format!("param kind = viscous\n{}", base_with("boundary right { kind = kind }\n"));
    let c = Case::new("set-word-use", &text);
    c.check(&["--set", "kind=typo"]).fails_with(&[
        &c.within("{ kind = kind }", "kind }"),
        "  note: command line: `kind` is set here\n       | --set kind=typo\n       |            ^^^^\n",
    ]);
    // Through a derived param: the error is at the box, which never
    // names `height`.
    let text = format!("param height = 2 m\nparam top = 2 * height\n{}", BASE.replace("(0, 0, 10, 2)", "(0, 0, 10, top)"));
    let c = Case::new("set-derived-use", &text);
    c.check(&["--set", "height=-1"]).fails_with(&[&c.at("(0, 0, 10, top)"), "`height` is set here\n       | --set height=-1\n"]);
    // A param the failing place does not use is not named.
    let c = Case::new("set-unrelated", &text.replace("param top = 2 * height", "param top = -2 m"));
    let out = c.check(&["--set", "height=5"]);
    assert!(!out.stderr().contains("is set here"), "{}", out.stderr());
    out.fails_with(&["box must be"]);
}

#[test]
fn a_switch_param_takes_a_number_on_the_command_line_and_refuses_other_words() {
    let text = format!("param tall = false\n{}", BASE.replace("(0, 0, 10, 2)", "(0, 0, 10, if(tall, 4, 2))"));
    Case::new("if-number-1", &text).check(&["--set", "tall=1"]).succeeds();
    Case::new("if-number-0", &text).check(&["--set", "tall=0"]).succeeds();
    let c = Case::new("if-word", &text);
    c.check(&["--set", "tall=maybe"]).fails_with(&[
        &c.within("if(tall, 4, 2)", "tall"),
        "the condition of `if` is `maybe`: expected true, false, yes, no or a number",
        "--set tall=maybe",
    ]);
}
