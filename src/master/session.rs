//! One simulation of an .ssd into an output directory: what `uvlm-fmu simulate` does.
//!
//! Writes `results.csv` (time, connected outputs, requested variables), `steps.csv`
//! (iterations and residuals per step) and `summary.json`, all complete up to an error; then,
//! when asked, a PNG plot of chosen variables.

use crate::fmi::import::{self, VariableKind};
use crate::master::accel::Acceleration;
use crate::master::cosim::{Coupling, Master, MasterOptions, Observer, RunSummary, StepRecord};
use crate::master::fmu_unit::FmuUnit;
use crate::master::shipped;
use crate::master::ssp::{self, ComponentSpec};
use crate::master::unit::CoSimUnit;
use crate::output::{plot_time_histories, ResultsWriter, Series};
use anyhow::{anyhow, bail, Context};
use std::path::{Path, PathBuf};

/// How components are run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Backend {
    /// Load each FMU's binary and call it through FMI.
    Fmu,
    /// Run the shipped models in-process without FMI (the FMU's modelDescription names the
    /// model); other FMUs still load through FMI.
    InProcess,
}

/// Options of a simulation; `None` takes the .ssd's DefaultExperiment or the FMUs' defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateOptions {
    /// Start time (s).
    pub start_time: Option<f64>,
    /// Stop time (s).
    pub stop_time: Option<f64>,
    /// Communication step (s).
    pub step_size: Option<f64>,
    /// Coupling scheme.
    pub coupling: Coupling,
    /// Acceleration of strong coupling.
    pub acceleration: Acceleration,
    /// Tolerance on the scaled interface residual.
    pub tolerance: f64,
    /// Maximum iterations per step.
    pub max_iterations: usize,
    /// Output directory.
    pub out_dir: PathBuf,
    /// Extra variables to record, as `component.variable`.
    pub record: Vec<String>,
    /// Variables to plot into `plot.png`, as `component.variable`.
    pub plot: Vec<String>,
    /// How components run.
    pub backend: Backend,
    /// Echo every message the FMUs log.
    pub verbose_fmu_log: bool,
}

impl Default for SimulateOptions {
    fn default() -> Self {
        let m = MasterOptions::default();
        SimulateOptions {
            start_time: None,
            stop_time: None,
            step_size: None,
            coupling: m.coupling,
            acceleration: m.acceleration,
            tolerance: m.tolerance,
            max_iterations: m.max_iterations,
            out_dir: PathBuf::from("out"),
            record: Vec::new(),
            plot: Vec::new(),
            backend: Backend::Fmu,
            verbose_fmu_log: false,
        }
    }
}

/// Where a simulation wrote its results, and its summary.
#[derive(Debug, Clone)]
pub struct SimulationReport {
    /// Time histories.
    pub results_csv: PathBuf,
    /// Iterations and residuals per step.
    pub steps_csv: PathBuf,
    /// Options, counts and warnings as JSON.
    pub summary_json: PathBuf,
    /// The plot, when variables were given to plot.
    pub plot_png: Option<PathBuf>,
    /// The run's summary.
    pub summary: RunSummary,
    /// The options actually used.
    pub options: MasterOptions,
}

impl SimulationReport {
    /// A few lines for the terminal.
    pub fn describe(&self) -> String {
        let s = &self.summary;
        let mut text = format!(
            "{} steps of {} s to t = {} s, {:?} coupling",
            s.steps.len(),
            self.options.step_size,
            self.options.stop_time,
            s.coupling
        );
        if s.coupling == Coupling::Strong {
            text.push_str(&format!(
                " ({:?}): iterations per step mean {:.2}, max {}; largest accepted residual {:.2e} (tolerance {:.1e})",
                self.options.acceleration,
                s.mean_iterations(),
                s.max_iterations(),
                s.max_residual(),
                self.options.tolerance
            ));
        }
        text.push_str(&format!(
            "\nresults: {}\nsteps:   {}\nsummary: {}",
            self.results_csv.display(),
            self.steps_csv.display(),
            self.summary_json.display()
        ));
        if let Some(p) = &self.plot_png {
            text.push_str(&format!("\nplot:    {}", p.display()));
        }
        text
    }
}

/// Open one component as a unit with the chosen backend.
pub fn open_unit(
    spec: &ComponentSpec,
    backend: Backend,
    verbose: bool,
) -> Result<Box<dyn CoSimUnit>, String> {
    if backend == Backend::InProcess {
        let description = import::read_description(&spec.source).map_err(|e| e.to_string())?;
        if let Some(unit) = shipped::in_process_unit(&description, &spec.name)? {
            return Ok(unit);
        }
    }
    let unit = FmuUnit::open(&spec.source, &spec.name).map_err(|e| e.to_string())?;
    unit.set_verbose(verbose);
    Ok(Box::new(unit))
}

/// Passes samples to the results writer and progress to a callback.
struct Reporting<'a> {
    writer: ResultsWriter,
    progress: &'a mut dyn FnMut(f64, f64),
    span: (f64, f64),
    time: Vec<f64>,
    plotted: Vec<(usize, Vec<f64>)>,
}

impl Observer for Reporting<'_> {
    fn begin(&mut self, labels: &[String]) -> std::io::Result<()> {
        self.writer.begin(labels)
    }

    fn sample(
        &mut self,
        time: f64,
        values: &[f64],
        step: Option<&StepRecord>,
    ) -> std::io::Result<()> {
        self.writer.sample(time, values, step)?;
        self.time.push(time);
        for (column, series) in self.plotted.iter_mut() {
            series.push(values[*column]);
        }
        let (start, stop) = self.span;
        (self.progress)(time, (time - start) / (stop - start));
        Ok(())
    }
}

/// Simulate the system in `ssd` with `options`; `progress` is told the time (s) and the
/// fraction done after each step.
///
/// On an error during the run, the files hold every step completed before it and
/// `summary.json` records the error; the error is returned.
pub fn simulate(
    ssd: &Path,
    options: &SimulateOptions,
    progress: &mut dyn FnMut(f64, f64),
) -> anyhow::Result<SimulationReport> {
    let mut open = |spec: &ComponentSpec| open_unit(spec, options.backend, options.verbose_fmu_log);
    let loaded = ssp::load(ssd, &mut open)?;
    let system = &loaded.system;

    let start_time = options.start_time.or(loaded.start_time).unwrap_or(0.0);
    let stop_time = options.stop_time.or(loaded.stop_time).ok_or_else(|| {
        anyhow!(
            "{}: no stop time: give --stop or a DefaultExperiment stopTime",
            ssd.display()
        )
    })?;
    let step_size = match options.step_size {
        Some(h) => h,
        None => system
            .units
            .iter()
            .filter_map(|u| u.default_experiment().step_size)
            .reduce(f64::min)
            .ok_or_else(|| {
                anyhow!("no step size: give --step (no FMU declares a DefaultExperiment stepSize)")
            })?,
    };
    let master_options = MasterOptions {
        start_time,
        stop_time,
        step_size,
        coupling: options.coupling,
        acceleration: options.acceleration,
        tolerance: options.tolerance,
        max_iterations: options.max_iterations,
        ..MasterOptions::default()
    };

    let resolve = |name: &str| -> anyhow::Result<_> {
        let (component, variable) = name
            .split_once('.')
            .ok_or_else(|| anyhow!("\"{name}\" is not of the form component.variable"))?;
        Ok(system.find(component, variable, "requested variable")?)
    };
    let mut extra = loaded.output_connectors.clone();
    for r in options
        .record
        .iter()
        .map(|n| resolve(n))
        .collect::<anyhow::Result<Vec<_>>>()?
    {
        if !extra.contains(&r) {
            extra.push(r);
        }
    }
    let plot_refs = options
        .plot
        .iter()
        .map(|n| resolve(n))
        .collect::<anyhow::Result<Vec<_>>>()?;
    for r in &plot_refs {
        if !extra.contains(r) {
            extra.push(*r);
        }
    }
    let mut master = Master::new(loaded.system, master_options.clone(), &extra)?;
    let labels = master.recorded_labels();
    let plotted = options
        .plot
        .iter()
        .map(|name| {
            labels
                .iter()
                .position(|l| l == name)
                .map(|c| (c, Vec::new()))
                .ok_or_else(|| anyhow!("cannot plot {name}: it is not a Real variable"))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;

    let writer = ResultsWriter::create(&options.out_dir)?;
    let (results_csv, steps_csv) = (writer.results_path(), writer.steps_path());
    let summary_json = options.out_dir.join("summary.json");
    let mut reporting = Reporting {
        writer,
        progress,
        span: (start_time, stop_time),
        time: Vec::new(),
        plotted,
    };
    let mut summary = RunSummary {
        coupling: master_options.coupling,
        warnings: Vec::new(),
        steps: Vec::new(),
    };
    let outcome = master.run_into(&mut reporting, &mut summary);
    write_summary(
        &summary_json,
        ssd,
        &master_options,
        &summary,
        outcome.as_ref().err(),
    )?;
    if let Err(e) = outcome {
        bail!(
            "{e} (results up to the failure in {}, {})",
            results_csv.display(),
            steps_csv.display()
        );
    }
    let plot_png = if reporting.plotted.is_empty() {
        None
    } else {
        let path = options.out_dir.join("plot.png");
        let labels: Vec<String> = plot_refs
            .iter()
            .map(|r| {
                let v = master.system().variable(*r);
                match &v.kind {
                    VariableKind::Real { unit: Some(u), .. } => {
                        format!("{} ({u})", master.system().label(*r))
                    }
                    _ => master.system().label(*r),
                }
            })
            .collect();
        let series: Vec<Series<'_>> = labels
            .iter()
            .zip(&reporting.plotted)
            .map(|(label, (_, values))| Series { label, values })
            .collect();
        let title = format!(
            "{} ({:?} coupling, h = {} s)",
            loaded.name, summary.coupling, step_size
        );
        plot_time_histories(&path, &title, &reporting.time, &series).map_err(|e| anyhow!(e))?;
        Some(path)
    };
    Ok(SimulationReport {
        results_csv,
        steps_csv,
        summary_json,
        plot_png,
        summary,
        options: master_options,
    })
}

fn write_summary(
    path: &Path,
    ssd: &Path,
    options: &MasterOptions,
    summary: &RunSummary,
    error: Option<&crate::master::MasterError>,
) -> anyhow::Result<()> {
    let json = serde_json::json!({
        "system": ssd.display().to_string(),
        "options": options,
        "coupling_used": summary.coupling,
        "steps": summary.steps.len(),
        "mean_iterations_per_step": summary.mean_iterations(),
        "max_iterations_per_step": summary.max_iterations(),
        "max_accepted_residual": summary.max_residual(),
        "warnings": summary.warnings,
        "error": error.map(|e| e.to_string()),
    });
    // Written whole to a temporary file and renamed, so the file is never half written.
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, serde_json::to_string_pretty(&json)?)
        .with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
