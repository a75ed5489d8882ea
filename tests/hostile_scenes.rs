//! Hostile scenes: input that once crashed, hung or ran the machine out of
//! memory ends in exit 2 with a located message, within seconds. Each test
//! is one class (tests/fuzz.rs mutates the shipped scenes at random; these
//! pin each class down). The harness is `common/bad_input.rs`.

mod common;

use std::time::{Duration, Instant};

use common::bad_input::*;

/// `demwave check` of a case must fail cleanly, quickly, with every fragment.
fn refused(c: &Case, extra: &[&str], fragments: &[&str]) {
    let start = Instant::now();
    c.check(extra).fails_with(fragments);
    assert!(start.elapsed() < Duration::from_secs(10), "took {:?}", start.elapsed());
}

#[test]
fn deep_parentheses_are_refused_at_the_first_one_too_deep() {
    let deep = format!("param x = {}1{}\n", "(".repeat(5000), ")".repeat(5000));
    let c = Case::new("deep-parens", &base_with(&deep));
    // The 65th parenthesis: column 11 + 64.
    let at = format!("{SCENE}:{}:75:", BASE.lines().count() + 1);
    refused(&c, &[], &[&at, "parentheses are nested more than 64 deep"]);
}

#[test]
fn deep_parentheses_in_a_set_value_are_refused() {
    let c = Case::new("deep-set", &base_with("param x = 1\n"));
    let value = format!("x={}1{}", "(".repeat(3000), ")".repeat(3000));
    refused(&c, &["--set", &value], &["--set x=", "parentheses are nested more than 64 deep"]);
}

#[test]
fn a_long_flat_sum_is_refused_where_it_grows_too_deep() {
    let sum = vec!["1"; 9000].join("+");
    let c = Case::new("flat-sum", &base_with(&format!("param x = {sum}\n")));
    // The 257th `+` sits at column 11 + 2 * 256 - 1.
    let at = format!("{SCENE}:{}:522:", BASE.lines().count() + 1);
    refused(&c, &[], &[&at, "nested more than 256 levels deep"]);
}

#[test]
fn long_chains_of_minus_signs_and_powers_are_refused() {
    let minus = format!("param x = {}1\n", "-".repeat(9000));
    refused(&Case::new("minus", &base_with(&minus)), &[], &["nested more than 256 levels deep"]);
    let power = format!("param x = {}\n", vec!["1"; 9000].join("^"));
    refused(&Case::new("power", &base_with(&power)), &[], &["nested more than 256 levels deep"]);
}

#[test]
fn a_chain_of_powers_is_still_read_from_the_right() {
    // 2^3^2 = 2^9 = 512 (not 8^2 = 64): a box 20 m wide, 40 x 4 disks.
    let c = Case::new("power-right", &BASE.replace("(0, 0, 10, 2)", "(0, 0, 2^3^2 / 25.6, 2)"));
    let out = c.check(&[]);
    assert_eq!(out.out.status.code(), Some(0), "{}", out.stderr());
    assert!(String::from_utf8_lossy(&out.out.stdout).contains("(160 disks"), "{}", String::from_utf8_lossy(&out.out.stdout));
}

#[test]
fn tiny_disks_are_refused_with_the_estimate_before_any_allocation() {
    let c = Case::new("tiny-radius", &BASE.replace("radius  = 0.25", "radius  = 1e-300"));
    refused(&c, &[], &[&c.at("pack ground"), "more disks than a number can count", "over the limit of 50000000 disks", "--max-disks"]);
    let c = Case::new("small-radius", &BASE.replace("radius  = 0.25", "radius  = 1e-4").replace("(0, 0, 10, 2)", "(0, 0, 1000, 1000)"));
    refused(&c, &[], &[&c.at("pack ground"), "about 2.50e13 disks", "GB)"]);
}

#[test]
fn huge_boxes_and_bricks_are_refused() {
    for (name, text) in [
        ("box-1e308", BASE.replace("(0, 0, 10, 2)", "(0, 0, 1e308, 2)")),
        ("box-2-64", BASE.replace("(0, 0, 10, 2)", "(0, 0, 18446744073709551616, 2)")),
    ] {
        let c = Case::new(name, &text);
        refused(&c, &[], &[&c.at("pack ground"), "over the limit of 50000000 disks"]);
    }
    let brick = BASE.replace("pattern = A", "pattern = B\n  r_min = 0.2\n  lambda = 1.5\n  seed = 1\n  brick = (1e9, 1e9)");
    let c = Case::new("brick-1e9", &brick);
    refused(&c, &[], &[&c.at("pack ground"), "its pbrick would hold about"]);
}

#[test]
fn the_disk_limit_is_raised_and_lowered_from_the_command_line() {
    // 20 x 4 = 80 disks.
    let c = Case::new("max-disks", BASE);
    let ok = c.check(&["--max-disks", "80"]);
    assert_eq!(ok.out.status.code(), Some(0), "{}", ok.stderr());
    refused(&c, &["--max-disks", "79"], &[&c.at("pack ground"), "about 80 disks, over the limit of 79 disks"]);
}

#[test]
fn pattern_c_rows_of_degenerate_disks_are_refused_instead_of_looping() {
    let text = BASE.replace("pattern = A", "pattern = C\n  r_min = 0.2\n  lambda = 1.5\n  seed = 1\n  row_radius = 1e-300");
    let c = Case::new("row-radius", &text);
    refused(&c, &[], &[&c.at("1e-300"), "`row_radius` (1e-300 m) must lie between a tenth of `r_min` and ten largest radii"]);
}

#[test]
fn a_time_step_of_zero_is_refused_with_the_numbers() {
    let bond = BASE.replace("E_c     = 1e9 Pa", "E_c = 1e9 Pa\n  bond { E_b = 1e9 Pa  radius_mult = 1e300 }");
    let c = Case::new("dt-zero", &bond);
    refused(&c, &[], &[&c.at("run {"), "the time step comes out as 0e0 s", "degenerate"]);
    let c = Case::new("dt-zero-spring", &base_with("boundary right { kind = viscous_spring  L = 1e-300 }\n"));
    refused(&c, &[], &[&c.at("run {"), "the time step comes out as 0e0 s"]);
}

#[test]
fn step_counts_past_the_limit_are_refused() {
    let c = Case::new("long-duration", &BASE.replace("duration = 0.01 s", "duration = 1e300 s"));
    refused(&c, &[], &[&c.at("run {"), "duration = 1e300 s", "over the limit of 1e10"]);
    let c = Case::new("stiff", &BASE.replace("E_c     = 1e9 Pa", "E_c = 1e300 Pa"));
    // So stiff that its eigenvalue overflows: a step of 0.
    refused(&c, &[], &[&c.at("run {"), "the time step comes out as 0e0 s"]);
    let c = Case::new("static-steps", &base_with("static { steps = 18446744073709551616 }\n"));
    refused(&c, &[], &[&c.at("18446744073709551616"), "`steps` (1.8446744073709552e19) is over the limit of 1e10 steps"]);
}

#[test]
fn histories_past_the_memory_limit_are_refused() {
    // 1e9 s at dt ~ 2.2e-4 s is over the step limit; 1e5 s is 4.5e8 steps,
    // each recorded: 3.6 GB a column.
    let text = base_with("monitor m { at = (5, 1)  record = vx, vy }\n").replace("duration = 0.01 s", "duration = 1e5 s");
    let c = Case::new("history-size", &text);
    refused(&c, &[], &[&c.at("monitor m"), "over the limit of 4 GiB", "every = "]);
}

#[test]
fn seeds_that_numbers_cannot_tell_apart_are_refused() {
    for seed in ["9007199254740992", "9007199254740993", "1e30"] {
        let text = BASE.replace("pattern = A", &format!("pattern = B\n  r_min = 0.2\n  lambda = 1.5\n  seed = {seed}"));
        let c = Case::new(&format!("seed-{seed}"), &text);
        refused(&c, &[], &[&c.at(seed), "`seed` must be a whole number from 0 to 2^53 - 1"]);
    }
}

#[test]
fn tables_that_never_end_or_lie_elsewhere_are_refused() {
    let c = Case::new("dev-zero", &base_with("wave w = table(\"/dev/zero\")\ndrive left { x = w }\n"));
    refused(&c, &[], &[&c.at("\"/dev/zero\""), "not a regular file"]);
    let c = Case::new("scene-dev-zero", BASE);
    let out = c.demwave(&["check", "/dev/zero"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/dev/zero: cannot read the scene file: it is not a regular file"));
}

#[test]
fn cr_line_breaks_count_as_lines() {
    let text = BASE.replace("radius  = 0.25", "radius  = -1");
    for (name, nl) in [("cr", "\r"), ("crlf", "\r\n")] {
        let c = Case::new(name, &text.replace('\n', nl));
        let at = format!("{SCENE}:8:13:");
        let out = c.check(&[]);
        let err = out.stderr();
        assert!(err.contains("\n     8 |   radius  = -1\n"), "{err}");
        out.fails_with(&[&at, "`radius` must be positive, got -1"]);
    }
}

#[test]
fn tabs_are_shown_so_the_caret_sits_under_the_text() {
    let c = Case::new("tabs", &BASE.replace("  radius  = 0.25", "\tradius\t= -1"));
    let out = c.check(&[]);
    let err = out.stderr();
    // The tab before `radius` to column 8, the one after it to 16.
    assert!(err.contains("|         radius  = -1\n"), "{err}");
    assert!(err.contains("|                   ^^\n"), "{err}");
    out.fails_with(&[&format!("{SCENE}:8:11:")]);
}

#[test]
fn invalid_utf8_is_reported_at_its_line_and_column() {
    let c = Case::new("utf8", BASE);
    let mut bytes = BASE.as_bytes().to_vec();
    let at = BASE.find("radius").unwrap();
    bytes.splice(at..at, [b'#', b' ', 0xff, b'\n', b' ', b' ']);
    std::fs::write(c.dir.join(SCENE), bytes).unwrap();
    refused(&c, &[], &[&format!("{SCENE}:8:5:"), "byte 0xFF is not UTF-8 text"]);
}
