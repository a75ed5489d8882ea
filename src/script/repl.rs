//! `demwave repl [SCENE]`: Rhai against a live model. With a terminal it
//! has a prompt, tab completion and history; piped, it reads commands line
//! by line without prompts (so sessions can be tested).

use std::cell::RefCell;
use std::io::{BufRead, IsTerminal};
use std::path::{Path, PathBuf};
use std::rc::Rc;

use rhai::{Dynamic, Engine, Scope, AST};

use super::api_world::WorldAccess;
use super::engine::EngineOptions;
use super::errors::{render_eval_error, render_parse_error};
use super::full_engine::new_engine;
use super::sandbox::Guard;
use super::session::{load_session, Session};
use crate::io::files::ReadAccess;

const HELP: &str = "\
demwave repl: Rhai against a loaded scene (the variable `sim`).
  sim.advance(100)            step 100 times          sim.run_to(0.5)     run to t = 0.5 s
  sim.t, sim.step, sim.dt     time, step, time step    sim.disks           number of disks
  sim.mean_vx(\"right\")        group mean (vx vy ux uy fx fy spin x y r mass)
  sim.vx(\"left\")              array per disk           sim.peak_abs_vx(g), sim.sum_fx(g)
  sim.history(\"P5.vx\")        a monitor's history      sim.last(\"P5.vx\"), sim.times()
  sim.set(\"beta_p\", 2.0)      set a param and rebuild  sim.reset(), sim.plan()
  sim.param(\"beta_p\")         a param's value          sim.params (all, as text)
  sim.save(\"repl\")            out/repl/histories.csv   print(x), or just an expression
  run(scene(\"f.dem\", #{beta_p: 1.2})).peak(\"P5.vx\")    a whole run as a value
commands: :help  :load FILE [NAME=VALUE ...]  :params  :plan  :groups  :quit";

struct Repl {
    engine: Engine,
    scope: Scope<'static>,
    functions: AST,
    errors: usize,
    /// The input line being run, 1-based: errors are numbered by it.
    line_no: usize,
}

impl Repl {
    fn load(&mut self, args: &str) -> Result<(), String> {
        let mut parts = args.split_whitespace();
        let file = parts.next().ok_or(":load needs a scene file")?;
        let sets: Vec<(String, String)> = parts.map(crate::lang::parse_override).collect::<Result<_, _>>()?;
        // The error is a rendered diagnostic that names the file already.
        let s = load_session(Path::new(file), &sets, &ReadAccess::anywhere(), new_engine).map_err(|e| match *e {
            rhai::EvalAltResult::ErrorRuntime(m, _) => m.to_string().trim_end().to_string(),
            other => render_eval_error(file, &other),
        })?;
        let n = s.with(|v| Ok(v.world.disks.len())).unwrap_or(0);
        self.scope.set_value("sim", s);
        println!("loaded {file}: {n} disks (as `sim`)");
        Ok(())
    }

    fn session(&self) -> Result<Session, String> {
        self.scope.get_value::<Session>("sim").ok_or_else(|| "no scene loaded: use :load FILE".to_string())
    }

    /// One line; an error is printed and counted and the session goes on.
    /// False when the session should end.
    fn feed(&mut self, line: &str) -> bool {
        self.line(line).unwrap_or_else(|e| {
            self.errors += 1;
            // Each input line is compiled alone, so Rhai numbers it 1.
            match e.strip_prefix("repl:1:") {
                Some(rest) => eprintln!("repl:{}:{rest}", self.line_no),
                None if e.starts_with("repl:") => eprintln!("{e}"),
                None => eprintln!("repl:{}: {e}", self.line_no),
            }
            true
        })
    }

    fn line(&mut self, line: &str) -> Result<bool, String> {
        let line = line.trim();
        if line.is_empty() || line.starts_with("//") {
            return Ok(true);
        }
        if let Some(cmd) = line.strip_prefix(':') {
            let (name, rest) = cmd.split_once(' ').unwrap_or((cmd, ""));
            match name {
                "q" | "quit" | "exit" => return Ok(false),
                "help" | "h" => println!("{HELP}"),
                "load" => self.load(rest)?,
                "params" => {
                    let s = self.session()?;
                    for (k, v) in &s.0.borrow().scene.params {
                        println!("{k} = {v}");
                    }
                }
                "plan" => print!("{}", self.session()?.0.borrow().compiled.plan.describe()),
                "groups" => {
                    let s = self.session()?;
                    for (g, m) in &s.0.borrow().groups {
                        println!("{g}: {} disks", m.len());
                    }
                }
                other => return Err(format!("unknown command :{other} (try :help)")),
            }
            return Ok(true);
        }
        let ast = self.engine.compile_with_scope(&self.scope, line).map_err(|e| render_parse_error("repl", &e))?;
        let all = self.functions.merge(&ast);
        let v: Dynamic = self.engine.eval_ast_with_scope(&mut self.scope, &all).map_err(|e| render_eval_error("repl", &e))?;
        self.functions = self.functions.merge(&ast.clone_functions_only());
        if !v.is_unit() {
            println!("{v}");
        }
        Ok(true)
    }
}

/// Completion of API names, commands, and the loaded scene's params and groups.
struct Completer {
    /// Top-level words: commands, functions, params, groups.
    words: Rc<RefCell<Vec<String>>>,
}

/// What a session value (`sim.`) has: the model queries of callbacks and
/// the session's own calls. A run value's (`peak`, `names`, ...) are not
/// a session's.
const SESSION_METHODS: &[&str] = &["advance", "run_to", "set", "reset", "params", "plan", "save"];

fn session_methods() -> impl Iterator<Item = &'static str> {
    let world = super::api_world::API_NAMES.iter().take_while(|n| *n != "scene").map(String::as_str);
    world.chain(SESSION_METHODS.iter().copied())
}

impl rustyline::completion::Completer for Completer {
    type Candidate = String;
    fn complete(&self, line: &str, pos: usize, _: &rustyline::Context<'_>) -> rustyline::Result<(usize, Vec<String>)> {
        let start = line[..pos].rfind(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':')).map(|i| i + 1).unwrap_or(0);
        let word = &line[start..pos];
        // After `NAME.`: the methods of a session; elsewhere the top-level words.
        let mut hits: Vec<String> = if line[..start].ends_with('.') {
            session_methods().filter(|w| w.starts_with(word)).map(str::to_string).collect()
        } else {
            self.words.borrow().iter().filter(|w| w.starts_with(word)).cloned().collect()
        };
        hits.sort();
        hits.dedup();
        Ok((start, hits))
    }
}
impl rustyline::hint::Hinter for Completer {
    type Hint = String;
}
impl rustyline::highlight::Highlighter for Completer {}
impl rustyline::validate::Validator for Completer {}
impl rustyline::Helper for Completer {}

/// Returns the number of failed commands.
pub fn repl(scene: Option<&Path>, sets: &[(String, String)]) -> Result<usize, String> {
    let guard = Guard::new(f64::INFINITY);
    let engine = new_engine(&EngineOptions { base: PathBuf::from("."), out_root: PathBuf::from("out"), guard });
    let mut r = Repl { engine, scope: Scope::new(), functions: AST::empty(), errors: 0, line_no: 0 };
    if let Some(p) = scene {
        let s = load_session(p, sets, &ReadAccess::anywhere(), new_engine).map_err(|e| render_eval_error(&p.display().to_string(), &e))?;
        r.scope.set_value("sim", s);
    }
    let words = Rc::new(RefCell::new(Vec::new()));
    let refresh_words = |r: &Repl, words: &Rc<RefCell<Vec<String>>>| {
        let mut w: Vec<String> = ["scene", "run", "load", "print", "save_csv", "save_text"].iter().map(|s| s.to_string()).collect();
        w.extend([":help", ":load", ":params", ":plan", ":groups", ":quit", "sim"].iter().map(|s| s.to_string()));
        if let Ok(s) = r.session() {
            let st = s.0.borrow();
            w.extend(st.scene.params.iter().map(|(k, _)| k.clone()));
            w.extend(st.groups.iter().map(|(g, _)| g.clone()));
        }
        *words.borrow_mut() = w;
    };
    refresh_words(&r, &words);
    let interactive = std::io::stdin().is_terminal();
    // Ctrl-C (SIGINT) during an advance stops it and returns to the prompt
    // (at the prompt the line editor takes it and clears the line).
    crate::io::interrupt::catch_signals()?;
    crate::io::interrupt::stop_scripts_too();
    if !interactive {
        // Piped input: lines read as bytes, so that one that is not UTF-8
        // is reported by its number and skipped, not the end of the session.
        let mut input = std::io::stdin().lock();
        let mut bytes = Vec::new();
        loop {
            bytes.clear();
            if input.read_until(b'\n', &mut bytes).map_err(|e| e.to_string())? == 0 {
                break;
            }
            r.line_no += 1;
            match std::str::from_utf8(&bytes) {
                Ok(line) => {
                    if !r.feed(line.trim_end_matches(['\n', '\r'])) {
                        break;
                    }
                }
                Err(e) => {
                    r.errors += 1;
                    eprintln!("repl:{}:{}: this line is not UTF-8 text; skipped", r.line_no, e.valid_up_to() + 1);
                }
            }
        }
        return Ok(r.errors);
    }
    // Tab lists every candidate (a unique one is inserted).
    let config = rustyline::Config::builder().completion_type(rustyline::CompletionType::List).build();
    let mut ed: rustyline::Editor<Completer, rustyline::history::DefaultHistory> =
        rustyline::Editor::with_config(config).map_err(|e| e.to_string())?;
    ed.set_helper(Some(Completer { words: words.clone() }));
    let history = std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".demwave_history"));
    if let Some(h) = &history {
        let _ = ed.load_history(h);
    }
    println!("demwave repl: :help for help, :quit to leave");
    loop {
        match ed.readline("demwave> ") {
            Ok(line) => {
                r.line_no += 1;
                let _ = ed.add_history_entry(line.as_str());
                if !r.feed(&line) {
                    break;
                }
                refresh_words(&r, &words);
            }
            Err(rustyline::error::ReadlineError::Interrupted) => continue,
            Err(_) => break,
        }
    }
    if let Some(h) = &history {
        let _ = ed.save_history(h);
    }
    Ok(0)
}
