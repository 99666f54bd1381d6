//! `uvlm-fmu flutter`: the flutter boundary of a case from the linearized lattice (every mode's
//! root against speed; the default for linear structures) or by time-marching sweeps and
//! bisection, or (with `--history-at`) the response at one speed with its plots and a VTK series.

use anyhow::Context;
use std::path::{Path, PathBuf};
use uvlm_fmu::analysis::case::{
    AeroelasticCase, ResolvedStructure, RunSpec, SpeedRange, StructureSpec,
};
use uvlm_fmu::analysis::coupled::CoupledHistory;
use uvlm_fmu::analysis::flutter_search::{linear_speeds, Boundary, FlutterResult};
use uvlm_fmu::analysis::linear_flutter::{
    coupled_state_matrix, linearize_case, FlutterProblem, LinearFlutterResult, StructureTime,
};
use uvlm_fmu::analysis::strip_theory::{modal_divergence_pressure, StripPlanform};
use uvlm_fmu::analysis::sweep_plot::{plot_flutter_sweep, SweepLabels};
use uvlm_fmu::analysis::vg_plot::plot_vg;
use uvlm_fmu::analysis::vtk::{solver_panels, VtkSeries};
use uvlm_fmu::analysis::wake_plot::{plot_wing_and_wake, ObliqueView};
use uvlm_fmu::modeset::ModeSet;
use uvlm_fmu::output::csv::CsvWriter;
use uvlm_fmu::output::npz::write_npz;
use uvlm_fmu::output::plot::{plot_time_histories, Series};
use uvlm_fmu::vlm::{SurfaceSpec, UnsteadySolver, UvlmConfig, WakeModel};

/// How the flutter boundary is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Roots of the linearized lattice coupled with the structure, tracked in speed (p-method).
    Linear,
    /// Coupled time-marching runs, a sweep and bisection on the growth rate.
    TimeMarching,
}

/// Speeds of a linear V-g sweep unless `--count` says otherwise.
const LINEAR_SPEED_COUNT: usize = 50;
/// Tolerance on a linear crossing's speed (m/s) unless `--tolerance` says otherwise.
const LINEAR_SPEED_TOLERANCE_M_S: f64 = 1e-4;

/// Options of the subcommand: a case file, or an elastic wing described by flags.
#[derive(clap::Args)]
pub struct Args {
    /// Case file (JSON; see examples/cases/).
    #[arg(long)]
    case: Option<PathBuf>,
    /// Without a case file: the elastic wing's mode-set file (from `uvlm-fmu modes`).
    #[arg(long, conflicts_with = "case", required_unless_present = "case")]
    mode_set: Option<PathBuf>,
    /// Without a case file: semispan of the rectangular wing (m), default the mode set's span.
    #[arg(long)]
    semispan: Option<f64>,
    /// Without a case file: chord (m).
    #[arg(long, required_unless_present = "case")]
    chord: Option<f64>,
    #[command(flatten)]
    lattice: super::LatticeOverrides,
    /// Air density (kg/m^3, overrides the case).
    #[arg(long)]
    density: Option<f64>,
    /// Lowest speed of the sweep (m/s).
    #[arg(long)]
    from: Option<f64>,
    /// Highest speed of the sweep (m/s).
    #[arg(long)]
    to: Option<f64>,
    /// Number of speeds of the sweep (linear method: 50 unless given).
    #[arg(long)]
    count: Option<usize>,
    /// Tolerance on the critical speed (m/s; linear method: 1e-4 unless given).
    #[arg(long)]
    tolerance: Option<f64>,
    /// How to find the boundary; default `linear` for a linear structure, `time-marching` for a
    /// cubic or freeplay one.
    #[arg(long, value_enum)]
    method: Option<Method>,
    /// Linear method: write the discrete-time state space (aerodynamics A, B, C, D, the gust
    /// input B_gust, D_gust at the control points, dt, and the coupled system's state matrix) at
    /// the flutter speed, or at `--state-space-speed`, to this NumPy .npz file.
    #[arg(long, value_name = "FILE.npz")]
    write_state_space: Option<PathBuf>,
    /// Speed (m/s) of the state space written by --write-state-space.
    #[arg(long, requires = "write_state_space")]
    state_space_speed: Option<f64>,
    /// Simulated time per run (s).
    #[arg(long)]
    duration: Option<f64>,
    /// Time step as a multiple of one chordwise panel's transit time (overrides the case).
    #[arg(long)]
    time_step_factor: Option<f64>,
    /// Instead of the search: run the case at this speed (m/s) and write its time histories
    /// and a picture of the wing and wake at the end; without a value, at the case's
    /// `history_speed_m_s`.
    #[arg(long, num_args = 0..=1, value_name = "U")]
    history_at: Option<Option<f64>>,
    /// Convect the wake freely (force-free, the paper's model) whatever the case says.
    #[arg(long)]
    free_wake: bool,
    /// With --history-at: the wake picture's viewing direction, azimuth from +x toward +y and
    /// elevation (degrees); default 225 25 (from above, ahead and to the left).
    #[arg(long, num_args = 2, value_names = ["AZ", "EL"], allow_negative_numbers = true)]
    view_deg: Option<Vec<f64>>,
    /// With --history-at: the length of wake the picture draws, in root chords of free-stream
    /// travel behind the trailing edge (the rows shed over the last C c / U seconds); the VTK
    /// series holds all of it. An untruncated wake drawn whole would shrink the wing to a dot.
    #[arg(long, value_name = "C", default_value_t = 10.0)]
    picture_wake_chords: f64,
    /// With --history-at: write a VTK frame of wing and wake every this many steps (0: none).
    #[arg(long, default_value_t = 0)]
    vtk_every: usize,
    /// Output folder (table, plots, VTK series).
    #[arg(long, default_value = "flutter_out")]
    out: PathBuf,
    /// Print the search's result as one JSON object on stdout (boundary, critical speed and
    /// frequency, bracket, every evaluated point) instead of the table.
    #[arg(long, conflicts_with = "history_at")]
    json: bool,
}

impl Args {
    /// The case: the file with the command line's overrides, or one built from the flags.
    fn case(&self) -> anyhow::Result<AeroelasticCase> {
        let mut case = match (&self.case, &self.mode_set) {
            (Some(path), _) => AeroelasticCase::load(path)?,
            (None, Some(path)) => elastic_wing_case(path, self.semispan, self.chord)?,
            (None, None) => anyhow::bail!("give --case FILE or --mode-set FILE --chord C"),
        };
        self.lattice.apply(&mut case)?;
        if let Some(rho) = self.density {
            case.aero.density_kg_m3 = rho;
        }
        let speeds = &mut case.speeds;
        speeds.from_m_s = self.from.unwrap_or(speeds.from_m_s);
        speeds.to_m_s = self.to.unwrap_or(speeds.to_m_s);
        speeds.count = self.count.unwrap_or(speeds.count);
        case.speed_tolerance_m_s = self.tolerance.unwrap_or(case.speed_tolerance_m_s);
        case.run.duration_s = self.duration.unwrap_or(case.run.duration_s);
        if self.free_wake {
            case.aero.wake = WakeModel::Free;
        }
        case.run.time_step_factor = self.time_step_factor.unwrap_or(case.run.time_step_factor);
        case.validate()?;
        Ok(case)
    }
}

/// A rectangular elastic wing on a mode set: lattice 4 x 16, flat wake of 10 chords, first
/// mode disturbed to a tip deflection of 1 % of the chord, 60 to 240 m/s.
fn elastic_wing_case(
    mode_set: &Path,
    semispan: Option<f64>,
    chord: Option<f64>,
) -> anyhow::Result<AeroelasticCase> {
    let set = ModeSet::load(mode_set)?;
    let chord = chord.context("--chord is required with --mode-set")?;
    let span = semispan.unwrap_or(set.stations_m[set.stations_m.len() - 1]);
    let chordwise = 4;
    let mut aero = UvlmConfig::single_wing(
        SurfaceSpec::rectangular(span, chord, chordwise, 16),
        100.0,
        1.225,
    );
    aero.wake = WakeModel::Prescribed;
    aero.max_wake_rows = Some(10 * chordwise);
    let tip_heave = set.modes[0].heave.last().copied().unwrap_or(1.0);
    let mut initial_q = vec![0.0; set.len()];
    initial_q[0] = 0.01 * chord / if tip_heave != 0.0 { tip_heave } else { 1.0 };
    Ok(AeroelasticCase {
        name: format!("elastic wing on {}", mode_set.display()),
        aero,
        structure: StructureSpec::ModeSet {
            path: mode_set.to_path_buf(),
        },
        speeds: SpeedRange {
            from_m_s: 60.0,
            to_m_s: 240.0,
            count: 4,
        },
        speed_tolerance_m_s: 1.0,
        run: RunSpec {
            duration_s: 1.0,
            time_step_factor: 1.0,
            initial_q,
            initial_qdot: Vec::new(),
            fit_skip_fraction: 0.2,
            start_from_static_equilibrium: false,
        },
        history_speed_m_s: None,
    })
}

/// Run the subcommand.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let case = args.case()?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create output folder {}", args.out.display()))?;
    match args.history_at {
        Some(speed) => {
            let speed = speed.or(case.history_speed_m_s).with_context(|| {
                format!(
                    "--history-at without a speed: case '{}' has no history_speed_m_s",
                    case.name
                )
            })?;
            history(&case, speed, args)
        }
        None => match method(&case, args.method)? {
            Method::Linear => linear_search(&case, args),
            Method::TimeMarching => {
                if args.write_state_space.is_some() {
                    anyhow::bail!("--write-state-space needs --method linear");
                }
                search(&case, &args.out, args.json)
            }
        },
    }
}

/// The method asked for, or the default for the case's structure.
fn method(case: &AeroelasticCase, asked: Option<Method>) -> anyhow::Result<Method> {
    let (cubic, freeplay) = match case.resolve_structure()? {
        ResolvedStructure::PitchPlunge(p, _) => {
            (p.k_h3 != 0.0 || p.k_alpha3 != 0.0, p.freeplay_rad != 0.0)
        }
        ResolvedStructure::Modal(_) => (false, false),
    };
    Ok(match asked {
        Some(Method::Linear) => {
            if cubic && !freeplay {
                eprintln!(
                    "note: --method linear analyses the structure's linear part (its springs' \
                     tangent at rest); limit cycles need --method time-marching"
                );
            }
            Method::Linear
        }
        Some(method) => method,
        None if cubic || freeplay => Method::TimeMarching,
        None => Method::Linear,
    })
}

/// A progress bar on stderr when it is a terminal, else a hidden one.
fn progress_bar(length: u64, what: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(length);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({elapsed})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

fn linear_search(case: &AeroelasticCase, args: &Args) -> anyhow::Result<()> {
    let speeds = linear_speeds(
        case.speeds.from_m_s,
        case.speeds.to_m_s,
        args.count.unwrap_or(LINEAR_SPEED_COUNT),
    );
    let tolerance = args.tolerance.unwrap_or(LINEAR_SPEED_TOLERANCE_M_S);
    let (aero, structure) = linearize_case(case)?;
    let (rings, strips, rows) = aero.sizes();
    if !args.json {
        println!(
            "linear flutter analysis: {} ({rings} bound rings, {strips} shed strips, {rows} wake rows)",
            case.name
        );
    }
    let problem = FlutterProblem::new(&aero, &structure, StructureTime::Continuous)?;
    let bar = progress_bar(speeds.len() as u64, "speeds");
    let result = problem.sweep(&speeds, tolerance, |k| bar.set_position(k as u64))?;
    bar.finish_and_clear();
    let table = args.out.join("flutter_vg.csv");
    let mut csv = CsvWriter::create(
        &table,
        &["speed_m_s", "mode", "sigma_1_s", "omega_rad_s", "g"],
    )?;
    for point in &result.points {
        for (mode, root) in point.roots.iter().enumerate() {
            csv.row(&[
                point.speed_m_s,
                (mode + 1) as f64,
                root.sigma_per_s,
                root.omega_rad_s,
                root.damping_g(),
            ])?;
        }
    }
    let plot = args.out.join("flutter_vg.png");
    plot_vg(
        &plot,
        &result,
        &format!("{}: V-g and V-f of every mode", case.name),
    )?;
    if let Some(path) = &args.write_state_space {
        let speed = args
            .state_space_speed
            .or(result.flutter().map(|f| f.speed_m_s))
            .unwrap_or(case.aero.freestream_m_s);
        let space = aero.state_space(speed);
        let coupled = coupled_state_matrix(&space, &structure);
        let dt = nalgebra::DMatrix::from_element(1, 1, space.dt_s);
        let points = aero.control_points();
        let control_points = nalgebra::DMatrix::from_fn(points.len(), 3, |i, k| points[i][k]);
        let u = nalgebra::DMatrix::from_element(1, 1, speed);
        write_npz(
            path,
            &[
                ("A", &space.a),
                ("B", &space.b),
                ("C", &space.c),
                ("D", &space.d),
                ("B_gust", &space.b_gust),
                ("D_gust", &space.d_gust),
                ("control_points", &control_points),
                ("dt", &dt),
                ("speed", &u),
                ("coupled_A", &coupled),
                ("M", &structure.mass),
                ("C_structure", &structure.damping),
                ("K", &structure.stiffness),
            ],
        )
        .with_context(|| format!("cannot write {}", path.display()))?;
        if !args.json {
            println!(
                "wrote the state space at {speed} m/s ({} aerodynamic states) to {}",
                space.a.nrows(),
                path.display()
            );
        }
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&linear_json(case, &result))?
        );
        return Ok(());
    }
    print_linear_table(&result);
    println!("wrote {} and {}", table.display(), plot.display());
    print_references(
        case,
        result.flutter().map(|f| (f.speed_m_s, f.frequency_rad_s)),
    )
}

fn print_linear_table(result: &LinearFlutterResult) {
    println!("{:>6} {:>18}", "mode", "in vacuo (rad/s)");
    for (mode, omega) in result.in_vacuo_rad_s.iter().enumerate() {
        println!("{:>6} {omega:>18.4}", mode + 1);
    }
    if result.crossings.is_empty() {
        println!("no flutter: every mode is damped over the speeds");
    }
    for c in &result.crossings {
        println!(
            "flutter of mode {} at {:.4} m/s, {:.4} rad/s",
            c.mode, c.speed_m_s, c.frequency_rad_s
        );
    }
    match result.divergence_speed_m_s {
        Some(u) => println!("divergence at {u:.4} m/s"),
        None => println!("no divergence at any speed"),
    }
}

/// The linear result as JSON, with the keys of the time-marching one (`boundary`,
/// `critical_speed_m_s`, `critical_frequency_rad_s`, `bracket_m_s`: the tracked speeds either
/// side of the crossing, `points`) and its own (`crossings`, `divergence_speed_m_s`, the roots).
fn linear_json(case: &AeroelasticCase, result: &LinearFlutterResult) -> serde_json::Value {
    let flutter = result.flutter();
    let bracket = flutter.map(|f| {
        let below = result
            .points
            .iter()
            .rev()
            .find(|p| p.speed_m_s <= f.speed_m_s)
            .map_or(f.speed_m_s, |p| p.speed_m_s);
        let above = result
            .points
            .iter()
            .find(|p| p.speed_m_s >= f.speed_m_s)
            .map_or(f.speed_m_s, |p| p.speed_m_s);
        [below, above]
    });
    let boundary = match flutter {
        Some(_) => "found",
        None if result
            .points
            .first()
            .is_some_and(|p| p.roots.iter().any(|r| r.sigma_per_s >= 0.0)) =>
        {
            "unstable_from_start"
        }
        None => "stable_throughout",
    };
    serde_json::json!({
        "case": case.name,
        "method": "linear",
        "boundary": boundary,
        "critical_speed_m_s": flutter.map(|f| f.speed_m_s),
        "critical_frequency_rad_s": flutter.map(|f| f.frequency_rad_s),
        "bracket_m_s": bracket,
        "crossings": result.crossings,
        "divergence_speed_m_s": result.divergence_speed_m_s,
        "in_vacuo_rad_s": result.in_vacuo_rad_s,
        "points": result.points,
    })
}

fn search(case: &AeroelasticCase, out: &Path, json: bool) -> anyhow::Result<()> {
    if !json {
        println!(
            "flutter search: {} ({} threads), {:.2} s per run",
            case.name,
            rayon::current_num_threads(),
            case.run.duration_s
        );
    }
    let bar = progress_bar(case.speeds.count as u64, "coupled runs");
    let result = case.flutter_search_with_progress(&|runs| {
        bar.set_length(bar.length().unwrap_or(0).max(runs as u64));
        bar.set_position(runs as u64);
    })?;
    bar.finish_and_clear();
    if !json {
        print_table(&result);
    }
    let table = out.join("flutter_sweep.csv");
    let mut csv = CsvWriter::create(
        &table,
        &[
            "speed_m_s",
            "growth_rate_1_s",
            "frequency_rad_s",
            "from_sweep",
        ],
    )?;
    for p in &result.points {
        csv.row(&[
            p.speed,
            p.stability.growth_rate_per_s,
            p.stability.frequency_rad_s,
            f64::from(u8::from(p.from_sweep)),
        ])?;
    }
    let plot = out.join("flutter_sweep.png");
    plot_flutter_sweep(
        &plot,
        &result,
        &SweepLabels {
            title: format!("{}: growth rate and frequency", case.name),
            speed_axis: "U (m/s)".into(),
            growth_axis: "growth rate sigma (1/s)".into(),
            frequency_axis: "frequency omega (rad/s)".into(),
        },
    )?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&result_json(case, &result))?
        );
    } else {
        println!("wrote {} and {}", table.display(), plot.display());
        print_references(case, result.critical())?;
    }
    Ok(())
}

/// The search's result as JSON: `boundary` is `found`, `stable_throughout` or
/// `unstable_from_start`; the critical speed (m/s), frequency (rad/s) and bracket are null
/// unless it was found.
fn result_json(case: &AeroelasticCase, result: &FlutterResult) -> serde_json::Value {
    let (boundary, critical, bracket) = match result.boundary {
        Boundary::Found {
            speed,
            frequency_rad_s,
            bracket,
        } => ("found", Some((speed, frequency_rad_s)), Some(bracket)),
        Boundary::StableThroughout => ("stable_throughout", None, None),
        Boundary::UnstableFromStart => ("unstable_from_start", None, None),
    };
    let points: Vec<serde_json::Value> = result
        .points
        .iter()
        .map(|p| {
            serde_json::json!({
                "speed_m_s": p.speed,
                "growth_rate_1_s": p.stability.growth_rate_per_s,
                "frequency_rad_s": p.stability.frequency_rad_s,
                "from_sweep": p.from_sweep,
            })
        })
        .collect();
    serde_json::json!({
        "case": case.name,
        "method": "time-marching",
        "boundary": boundary,
        "critical_speed_m_s": critical.map(|c| c.0),
        "critical_frequency_rad_s": critical.map(|c| c.1),
        "bracket_m_s": bracket.map(|b| [b.0, b.1]),
        "points": points,
    })
}

fn print_table(result: &FlutterResult) {
    println!(
        "{:>12} {:>14} {:>14} {:>8}",
        "U (m/s)", "sigma (1/s)", "omega (rad/s)", "from"
    );
    for p in &result.points {
        println!(
            "{:>12.4} {:>14.5} {:>14.4} {:>8}",
            p.speed,
            p.stability.growth_rate_per_s,
            p.stability.frequency_rad_s,
            if p.from_sweep { "sweep" } else { "bisect" }
        );
    }
    match result.boundary {
        Boundary::Found {
            speed,
            frequency_rad_s,
            bracket,
        } => println!(
            "critical speed {speed:.4} m/s, frequency {frequency_rad_s:.4} rad/s (bracket {:.4} .. {:.4} m/s)",
            bracket.0, bracket.1
        ),
        Boundary::StableThroughout => println!("no flutter: every speed of the sweep decays"),
        Boundary::UnstableFromStart => {
            println!("unstable already at the lowest speed: lower the sweep's start")
        }
    }
}

/// The classical references the case can be compared with, and the critical speed (m/s) and
/// frequency (rad/s) found, if any, in their terms.
fn print_references(case: &AeroelasticCase, critical: Option<(f64, f64)>) -> anyhow::Result<()> {
    if let Some((section, b, omega_alpha)) = case.typical_section() {
        if let Some(vg) = section.vg_flutter() {
            let (u, w) = (
                vg.speed_index * b * omega_alpha,
                vg.frequency_ratio * omega_alpha,
            );
            println!("Theodorsen (V-g, 2-D): {u:.4} m/s, {w:.4} rad/s");
            if let Some((speed, frequency_rad_s)) = critical {
                println!(
                    "  U_F / (b omega_alpha) = {:.4} (Theodorsen {:.4}), omega_F / omega_alpha = {:.4} (Theodorsen {:.4})",
                    speed / (b * omega_alpha),
                    vg.speed_index,
                    frequency_rad_s / omega_alpha,
                    vg.frequency_ratio
                );
            }
        }
    }
    if let ResolvedStructure::Modal(set) = case.resolve_structure()? {
        let wing = &case.aero.surfaces[0];
        let planform = StripPlanform::thin_airfoil(wing);
        if let Some(q) = modal_divergence_pressure(&set, &planform)? {
            println!(
                "strip-theory divergence (2 pi lift slope): q_D = {q:.1} Pa, U_D = {:.2} m/s at {} kg/m^3",
                (2.0 * q / case.aero.density_kg_m3).sqrt(),
                case.aero.density_kg_m3
            );
        }
    }
    Ok(())
}

/// One run at `speed`: CSV and PNG time histories, per-channel frequencies, VTK frames.
fn history(case: &AeroelasticCase, speed: f64, args: &Args) -> anyhow::Result<()> {
    let structure = case.resolve_structure()?;
    let (mut run, dt) = case.coupled_run(&structure, speed)?;
    let steps = case.steps(dt);
    let chords = args.picture_wake_chords;
    if !(chords.is_finite() && chords > 0.0) {
        anyhow::bail!("--picture-wake-chords {chords} must be a positive number of chords");
    }
    // One wake row a step, each U dt long as shed.
    let drawn_rows = (chords * case.aero.surfaces[0].root_chord_m / (speed * dt)).ceil();
    println!("{} at {speed} m/s: {steps} steps of {dt:.5} s", case.name);
    if let Some(warning) = run
        .aero()
        .steady_start()
        .and_then(|s| s.unsettled_warning())
    {
        eprintln!("uvlm-fmu: warning: {warning}");
    }
    let mut vtk = (args.vtk_every > 0)
        .then(|| VtkSeries::create(&args.out.join("vtk"), "wing"))
        .transpose()?;
    let history = run.march_with(dt, steps, |k, state| {
        if let Some(series) = vtk.as_mut().filter(|_| k % args.vtk_every == 0) {
            let parts = solver_panels(state.aero(), true);
            series
                .write_frame(state.aero().time(), &parts)
                .map_err(|e| uvlm_fmu::analysis::coupled::CoupledError::Output(e.to_string()))?;
        }
        Ok(())
    })?;
    println!("{}", wake_size(run.aero()));
    let wake_png = args.out.join("wake.png");
    let all_rows = run.aero().wake_lattice().iter().map(|w| w.rows - 1).max();
    let drawn = match all_rows {
        Some(rows) if (rows as f64) > drawn_rows => {
            format!(" (the first {drawn_rows} of its {rows} rows drawn)")
        }
        _ => String::new(),
    };
    plot_wing_and_wake(
        &wake_png,
        run.aero(),
        &format!(
            "{} at {speed} m/s, t = {:.3} s: circulation, {:?} wake{drawn}",
            case.name,
            run.aero().time(),
            case.aero.wake
        ),
        match args.view_deg.as_deref() {
            Some(&[azimuth_deg, elevation_deg]) => ObliqueView {
                azimuth_deg,
                elevation_deg,
            },
            _ => ObliqueView::default(),
        },
        Some(drawn_rows as usize),
    )?;
    println!("wrote {}", wake_png.display());
    let names = structure.coordinate_names();
    write_history(
        &history,
        &names,
        &args.out,
        &format!("{} at {speed} m/s", case.name),
    )?;
    report_channels(&history, &names, case.run.fit_skip_fraction)?;
    if let Some(series) = vtk {
        println!(
            "wrote {} frames, collection {}",
            series.len(),
            series.collection_path().display()
        );
    }
    Ok(())
}

/// The wake's size now, what each free-wake step's Biot-Savart sums grow with: its longest
/// sheet in ring rows, its rings and vortex segments (counted once: a symmetric case's mirror
/// image doubles what the sums see).
fn wake_size(solver: &UnsteadySolver) -> String {
    let (mut rows, mut rings, mut segments) = (0, 0, 0);
    for sheet in solver.wake_lattice() {
        rows = rows.max(sheet.rows - 1);
        rings += sheet.gamma.len();
        // Spanwise segments on every node row, chordwise ones between node rows.
        segments += sheet.rows * (sheet.cols - 1) + (sheet.rows - 1) * sheet.cols;
    }
    format!(
        "wake at t = {:.3} s: {rows} ring rows, {rings} rings, {segments} vortex segments",
        solver.time()
    )
}

fn write_history(
    history: &CoupledHistory,
    names: &[String],
    out: &Path,
    title: &str,
) -> anyhow::Result<()> {
    // Three strips, as the paper's Fig. 11: those nearest 15 %, 50 % and 85 % of the semispan
    // (by position, not index: with cosine spacing the last strips crowd at the tip).
    let semispan = history.strip_y_m.iter().fold(0.0f64, |m, y| m.max(y.abs()));
    let picks: Vec<usize> = [0.15, 0.5, 0.85]
        .iter()
        .filter_map(|f| {
            (0..history.strip_y_m.len()).min_by(|&a, &b| {
                let off = |s: usize| (history.strip_y_m[s].abs() - f * semispan).abs();
                off(a).total_cmp(&off(b))
            })
        })
        .collect();
    let mut header: Vec<String> = vec!["time_s".into()];
    header.extend(names.iter().cloned());
    header.extend((1..=history.loads.len()).map(|i| format!("Q{i}")));
    header.extend(["CL".into(), "CM".into()]);
    for &s in &picks {
        header.push(format!("cn(y={:.3})", history.strip_y_m[s]));
        header.push(format!("cm(y={:.3})", history.strip_y_m[s]));
    }
    let path = out.join("history.csv");
    let refs: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut csv = CsvWriter::create(&path, &refs)?;
    for k in 0..history.time_s.len() {
        let mut row = vec![history.time_s[k]];
        row.extend(history.q.iter().map(|c| c[k]));
        row.extend(history.loads.iter().map(|c| c[k]));
        row.extend([history.cl[k], history.cm[k]]);
        for &s in &picks {
            row.extend([history.strip_cn[s][k], history.strip_cm[s][k]]);
        }
        csv.row(&row)?;
    }
    let motion: Vec<Series> = names
        .iter()
        .zip(&history.q)
        .map(|(label, values)| Series { label, values })
        .collect();
    let motion_png = out.join("history_motion.png");
    plot_time_histories(&motion_png, title, &history.time_s, &motion)
        .map_err(anyhow::Error::msg)?;
    let section_labels: Vec<String> = picks
        .iter()
        .flat_map(|&s| {
            let y = history.strip_y_m[s];
            [format!("cn at y = {y:.2} m"), format!("cm at y = {y:.2} m")]
        })
        .collect();
    let section: Vec<Series> = picks
        .iter()
        .flat_map(|&s| [&history.strip_cn[s], &history.strip_cm[s]])
        .zip(&section_labels)
        .map(|(values, label)| Series { label, values })
        .collect();
    let section_png = out.join("history_sections.png");
    plot_time_histories(&section_png, title, &history.time_s, &section)
        .map_err(anyhow::Error::msg)?;
    println!(
        "wrote {}, {} and {}",
        path.display(),
        motion_png.display(),
        section_png.display()
    );
    Ok(())
}

/// Each coordinate's strongest mode, fitted on its own: below the critical speed each moves at
/// its own period, above it they share one.
fn report_channels(
    history: &CoupledHistory,
    names: &[String],
    skip_fraction: f64,
) -> anyhow::Result<()> {
    for (channel, name) in names.iter().enumerate() {
        let window = history.fraction_window(skip_fraction, 1.0);
        if let Some(m) = history.strongest_oscillation(channel, window)? {
            println!(
                "{name}: strongest mode omega = {:.4} rad/s (period {:.4} s), sigma = {:.5} 1/s",
                m.frequency_rad_s,
                2.0 * std::f64::consts::PI / m.frequency_rad_s,
                m.growth_rate_per_s
            );
        }
    }
    Ok(())
}
