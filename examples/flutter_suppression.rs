//! Flutter-suppression feedback on mAEWing2 (issue 14 part 4),
//! library-driven:
//!
//! ```text
//! cargo run --release --example flutter_suppression [OUT_DIR]
//! ```
//!
//! The loop of `studies/maewing2_feedback.toml` (`q_cb` to the blended
//! command `delta_4 + b delta_5`): minimize the feedback effort
//! `||K||_F^2 = gain^2 (1 + b^2)` over the gain and the blend weight `b`
//! subject to a KS damping margin of the closed loop,
//! `ks_damping(zeta_min=0.005,rho=400,points=41) <= 0` over 40..100 kt
//! (every oscillatory pole damped by at least ~0.005 there). Exact
//! gradients of the closed-loop KS through the evaluation path.
//!
//! Writes `OUT_DIR` (default `target/flutter_suppression`):
//! `maewing2_closed_loop.toml` (the optimal loop: run `flexdyn flutter` on
//! it for the closed-loop V-g and root locus), `flutter_suppression.md`
//! (open vs closed loop flutter speed, gains, margins, a gain schedule).

use flexdyn::analysis::loop_margins;
use flexdyn::analysis::response::log_space;
use flexdyn::evaluate::{evaluate, parse_speed, Design, Output, Request};
use flexdyn::model::ModelKind;
use flexdyn::optimize::{
    minimize, DesignObjective, DesignProblem, EffortProblem, Options, OutputConstraint,
};
use std::fmt::Write;

const KS: &str = "ks_damping(zeta_min=0.005,rho=400,points=41)";

/// The effort problem over `range` (gain in [-0.012, 0], blend in [0, 3]).
fn problem(
    v: &flexdyn::vehicle::Vehicle<f64>,
    range: &str,
) -> Result<EffortProblem, Box<dyn std::error::Error>> {
    let mut d = Design::new(v.clone());
    d.add("feedback[0].gain", -0.012, 0.0, Some(0.01))?;
    d.add("feedback[0].blend[1]", 0.0, 3.0, Some(1.0))?;
    let ks: Output = KS.parse()?;
    let cons = vec![OutputConstraint {
        output: ks.clone(),
        range: Some(range.into()),
        lower: f64::NEG_INFINITY,
        upper: 0.0,
        at: None,
    }];
    // the inner objective (ignored) shares the constraint's sweep
    let p = DesignProblem::new(d, ModelKind::Elastic, DesignObjective::Minimize(ks), cons)?;
    Ok(EffortProblem::new(p)?)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/flutter_suppression".into());
    std::fs::create_dir_all(&dir)?;
    let mut v = flexdyn::load("studies/maewing2_feedback.toml")?;
    v.feedback[0].gain = 0.0;
    v.feedback[0].blend = vec![1.0, 1.0];
    let kt = parse_speed("1kt", v.units)?;
    let p = problem(&v, "40kt..100kt")?;
    let t = std::time::Instant::now();
    let sol = minimize(&p, &p.inner().z0(), &Options::default())?;
    let elapsed = t.elapsed();
    let x = p.inner().to_physical(&sol.x);
    let mut cl = v.clone();
    cl.feedback[0].gain = x[0];
    cl.feedback[0].blend[1] = x[1];

    // open vs closed loop: flutter speed over 30..150 kt, KS over 40..100 kt
    let outs = Output::parse_list(&format!("flutter.speed, {KS}"))?;
    let report = |veh: &flexdyn::vehicle::Vehicle<f64>| -> Result<(String, f64), Box<dyn std::error::Error>> {
        let d = Design::new(veh.clone());
        let bff = evaluate(
            &d,
            &Request::new(ModelKind::Elastic, outs[..1].to_vec()).with_range("30kt..150kt", veh)?,
        )?;
        let ks = evaluate(
            &d,
            &Request::new(ModelKind::Elastic, outs[1..].to_vec()).with_range("40kt..100kt", veh)?,
        )?
        .value(0)?;
        let bff = match bff.value(0) {
            Ok(s) => format!("{:.2} kt", s / kt),
            Err(_) => "none in 30..150 kt".into(),
        };
        Ok((bff, ks))
    };
    let (bff0, ks0) = report(&v)?;
    let (bff1, ks1) = report(&cl)?;
    let mut md = String::from("# Flutter-suppression feedback on mAEWing2\n\n");
    let _ = writeln!(
        md,
        "Command: `cargo run --release --example flutter_suppression`. Loop: `q_cb` -> \
         `delta_4 + b delta_5`, `u = gain (1, b) q_cb`. minimize `||K||_F^2 = gain^2 (1 + b^2)` \
         subject to `{KS} <= 0` over 40..100 kt. SQP: {} in {} iterations (KKT {:.1e}, {:.2} s).\n",
        sol.status,
        sol.iterations,
        sol.kkt_residual,
        elapsed.as_secs_f64()
    );
    let _ = writeln!(
        md,
        "| | gain (rad per rad/s) | b | BFF speed | KS 40..100 kt |\n|---|---|---|---|---|\n\
         | open loop | 0 | - | {bff0} | {ks0:.4} |\n| closed loop | {:.5} | {:.4} | {bff1} | {ks1:.4} |\n",
        x[0], x[1]
    );
    println!(
        "{} in {} iterations: gain {:.5}, b {:.4}; BFF open {bff0}, closed {bff1}; KS {ks0:.4} -> {ks1:.4}",
        sol.status, sol.iterations, x[0], x[1]
    );

    // gain and phase margins at the loop break (blended command)
    let omegas = log_space(0.5, 200.0, 800)?;
    let _ = writeln!(
        md,
        "Margins at the loop break point (the blended command), elastic model:\n\n\
         | speed (kt) | open-loop unstable poles | gain margin (dB) at rad/s | phase margin (deg) at rad/s |\n|---|---|---|---|"
    );
    for s in [50.0, 65.0, 80.0, 95.0] {
        let mut at = cl.clone();
        at.flight.speed = s * kt;
        let m = loop_margins(&at, ModelKind::Elastic, 0, &omegas)?;
        let f = |m: Option<flexdyn::analysis::Margin>| {
            m.map_or("-".into(), |m| format!("{:.2} at {:.2}", m.value, m.omega))
        };
        let _ = writeln!(
            md,
            "| {s:.0} | {} | {} | {} |",
            m.open_loop_unstable,
            f(m.gain_margin_db),
            f(m.phase_margin_deg)
        );
        println!(
            "{s:.0} kt: open-loop unstable {}, GM {}, PM {}",
            m.open_loop_unstable,
            f(m.gain_margin_db),
            f(m.phase_margin_deg)
        );
    }

    // gain schedule: the same problem on narrow speed bands
    let _ = writeln!(
        md,
        "\nGain schedule (same problem, KS over V +- 2 kt):\n\n| V (kt) | status | gain | b |\n|---|---|---|---|"
    );
    for s in [60.0, 70.0, 80.0, 90.0, 100.0] {
        let band = format!("{}kt..{}kt", s - 2.0, s + 2.0);
        let ps = problem(&v, &band)?;
        let so = minimize(&ps, &ps.inner().z0(), &Options::default())?;
        let xs = ps.inner().to_physical(&so.x);
        let _ = writeln!(
            md,
            "| {s:.0} | {} | {:.5} | {:.4} |",
            so.status, xs[0], xs[1]
        );
        println!(
            "schedule {s:.0} kt: {} gain {:.5} b {:.4}",
            so.status, xs[0], xs[1]
        );
    }
    let file = format!("{dir}/maewing2_closed_loop.toml");
    std::fs::write(
        &file,
        flexdyn::vehicle::write::to_toml(
            &cl,
            "mAEWing2 with the optimal flutter-suppression loop (examples/flutter_suppression.rs)",
        ),
    )?;
    let _ = writeln!(
        md,
        "\nClosed-loop V-g and velocity root locus: `flexdyn flutter {file} --plot {dir}`.\n"
    );
    std::fs::write(format!("{dir}/flutter_suppression.md"), md)?;
    println!("report: {dir}/flutter_suppression.md, closed-loop aircraft: {file}");
    Ok(())
}
