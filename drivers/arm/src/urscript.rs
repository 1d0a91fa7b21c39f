//! URScript generation: one `def … end` program per pick-and-place of a [`ValidatedPlan`] (and one
//! for the way home), `movel` with `r=0` between the plan's validated waypoints, speeds from the
//! config capped again by the hard caps, the vacuum output, and a run token written to an output
//! register first so that the driver knows the program running is its own.
//!
//! Waypoints: [`super::toolpath`]'s tool moves, mapped from the table frame to the controller base
//! by the calibration, each a `movel`; the way home goes to the recorded home. Every segment is then
//! checked again in the base frame at samples 5 mm apart ([`check_movel`]): inside the safety box
//! (mapped back to the table), inside the base-frame envelope (the last check before bytes leave:
//! a wrong calibration is caught on what the arm receives), reachable by the arm model, and with
//! joint speeds under the hard cap (a `movel` is slowed for its joints, refused where a joint jumps:
//! a wrist flip, a change of IK branch, a singularity).

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use serde::Serialize;
use srem_robot::{Joints, Phase, SAFETY_BOX, TIP_OFFSET_M, ValidatedPlan, forward_kinematics, ik_solutions};

use super::config::{ArmConfig, HARD_MAX_JOINT_SPEED_RAD_S, HARD_MAX_TOOL_ACCEL_M_S2, HARD_MAX_TOOL_SPEED_M_S, IoBank};
use super::driver::StepCommon;
use super::envelope::BaseEnvelope;
use super::frames::{Calibration, ur_pose};
use super::toolpath::{Pace, ToolMove, tool_groups};
use crate::error::{ArmError, Result};

/// What the progress register holds once a program has run to its end.
pub const PROGRESS_DONE: i32 = 999;
/// What it holds when the vacuum sensor did not confirm a grip (the program halted).
pub const PROGRESS_NO_VACUUM: i32 = -2;

/// Reach is checked along every segment at least this often, metres.
const REACH_SAMPLE_M: f64 = 0.005;

/// One command of a program, in the base frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Command {
    /// `movel` to a TCP pose.
    MoveL {
        /// Target `[x, y, z, rx, ry, rz]` in the base frame.
        pose_base: [f64; 6],
        /// Tool speed, m/s.
        speed_m_s: f64,
        /// Tool acceleration, m/s².
        accel_m_s2: f64,
        /// What the move is for.
        phase: Phase,
    },
    /// The vacuum valve on or off, then the settle wait (and, on, the sensor check).
    Vacuum {
        /// On or off.
        on: bool,
    },
}

/// One generated program.
#[derive(Debug, Clone, Serialize)]
pub struct Program {
    /// Its index, action, object, tool path and predicted duration.
    #[serde(flatten)]
    pub common: StepCommon,
    /// The run token the program writes first.
    pub run_token: i32,
    /// The commands, in order.
    pub commands: Vec<Command>,
    /// The exact URScript text sent.
    pub script: String,
    /// Where the TCP was (base frame) when the preview was made, for a program that starts where
    /// the arm is (the way home after a Stop); `None`: it starts at the recorded home.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub from_pose_base: Option<[f64; 6]>,
}

impl Program {
    /// The last commanded pose (where the tool must be when the program ends).
    pub fn last_pose_base(&self) -> Option<[f64; 6]> {
        self.commands.iter().rev().find_map(|c| match c {
            Command::MoveL { pose_base, .. } => Some(*pose_base),
            Command::Vacuum { .. } => None,
        })
    }
}

/// The TCP pose of joints for a tool `tcp_length_m` past the flange, in the base frame.
pub fn tcp_of_joints(joints: &Joints, tcp_length_m: f64) -> Isometry3<f64> {
    forward_kinematics(joints).flange_in_world() * Translation3::new(0.0, 0.0, tcp_length_m)
}

/// A joint moving more than this between two samples of a `movel` (at most 5 mm apart) is a change
/// of IK branch (a wrist flip, an elbow turning over) or a path at a singularity: the move is
/// refused, radians. It also bounds the slowing: a joint turning at most 0.3 rad per 5 mm of tool
/// travel is kept under the cap by a tool at 16 mm/s or faster.
pub const BRANCH_JUMP_RAD: f64 = 0.3;
/// A slowed `movel` keeps its fastest joint at this fraction of the cap.
const SLOWED_JOINT_SPEED_FRACTION: f64 = 0.9;

/// Where the tool and the arm are between two `movel`s, base frame.
#[derive(Debug, Clone, Copy)]
pub struct ArmAt {
    /// The TCP pose, base frame.
    pub tcp_base: Isometry3<f64>,
    /// The joints (the branch followed from the recorded home), radians.
    pub joints: Joints,
}

impl ArmAt {
    /// The arm at `config`'s recorded home joints.
    pub fn home(config: &ArmConfig) -> ArmAt {
        ArmAt {
            tcp_base: tcp_of_joints(&config.home.joints_rad, config.tool.tcp_length_m),
            joints: config.home.joints_rad,
        }
    }
}

/// What every pose sent is checked against.
pub struct MoveLimits<'a> {
    /// Maps table points into the base frame.
    pub calibration: &'a Calibration,
    /// The base-frame envelope.
    pub envelope: BaseEnvelope,
    /// Flange to cup tip, metres.
    pub tcp_length_m: f64,
}

impl<'a> MoveLimits<'a> {
    /// `config`'s envelope and tool, with `calibration`.
    pub fn of(config: &ArmConfig, calibration: &'a Calibration) -> Result<MoveLimits<'a>> {
        Ok(MoveLimits {
            calibration,
            envelope: config.envelope()?,
            tcp_length_m: config.tool.tcp_length_m,
        })
    }
}

/// A checked `movel`: where the arm ends and the tool speed to command (the requested speed, or
/// less where the joints need it).
#[derive(Debug, Clone, Copy)]
pub struct CheckedMove {
    /// The arm at the target.
    pub end: ArmAt,
    /// Tool speed, m/s.
    pub speed_m_s: f64,
}

/// Checks one `movel` from `from` to `target` (base frame) at `speed_m_s` and `accel_m_s2`, at
/// samples at most 5 mm apart: each inside the safety box (mapped back to the table), inside the
/// base-frame envelope, and reachable by the arm model on the branch nearest the previous sample's
/// joints. Joint speeds are the joint-space step between samples over the sample's time at the
/// trapezoid's peak tool speed (an upper bound): over [`HARD_MAX_JOINT_SPEED_RAD_S`] the move is
/// slowed to keep them under it; a joint jumping more than [`BRANCH_JUMP_RAD`] between samples is
/// refused. The error names the point.
pub fn check_movel(
    from: &ArmAt,
    target: &Isometry3<f64>,
    speed_m_s: f64,
    accel_m_s2: f64,
    limits: &MoveLimits<'_>,
) -> Result<CheckedMove, String> {
    let to_table = |base: &Isometry3<f64>| limits.calibration.base_from_table.inverse() * base;
    let at = from.tcp_base;
    let length_m = (target.translation.vector - at.translation.vector).norm();
    let turn_rad = at.rotation.angle_to(&target.rotation);
    if length_m < 1e-6 && turn_rad > 1e-3 {
        return Err(format!(
            "a movel turns the tool {turn_rad:.3} rad without moving it: its joint speeds are unknown"
        ));
    }
    let n = ((length_m / REACH_SAMPLE_M).ceil() as usize).max(1);
    let peak_m_s = speed_m_s.min((length_m * accel_m_s2).sqrt());
    let sample_s = length_m / n as f64 / peak_m_s;
    let mut q = from.joints;
    let mut fastest_rad_s = 0.0_f64;
    for k in 0..=n {
        let f = k as f64 / n as f64;
        let p = at.translation.vector.lerp(&target.translation.vector, f);
        let r: UnitQuaternion<f64> = at.rotation.slerp(&target.rotation, f);
        let sample = Isometry3::from_parts(Translation3::from(p), r);
        let table_point = Point3::from(to_table(&sample).translation.vector);
        let on_table = format!(
            "({:.3}, {:.3}, {:.3}) m on the table",
            table_point.x, table_point.y, table_point.z
        );
        if !SAFETY_BOX.contains(&table_point) {
            return Err(format!("the tool would pass {on_table}, outside the safety box"));
        }
        limits
            .envelope
            .check(p.into())
            .map_err(|why| format!("sample {k} of {n} ({on_table}): {why}"))?;
        let model_tip = sample * Translation3::new(0.0, 0.0, TIP_OFFSET_M - limits.tcp_length_m);
        let Some(next) = ik_solutions(&model_tip, &q).first().copied() else {
            return Err(format!("{on_table} is out of the arm's reach"));
        };
        if k > 0 {
            let (joint, step_rad) = next
                .iter()
                .zip(&q)
                .map(|(a, b)| (a - b).abs())
                .enumerate()
                .fold((0, 0.0_f64), |m, (j, d)| if d > m.1 { (j, d) } else { m });
            if step_rad > BRANCH_JUMP_RAD {
                return Err(format!(
                    "joint {} would jump {step_rad:.2} rad between two samples {:.1} mm apart near {on_table} \
                     (a wrist flip or a change of IK branch)",
                    joint + 1,
                    length_m / n as f64 * 1000.0
                ));
            }
            if sample_s > 0.0 {
                fastest_rad_s = fastest_rad_s.max(step_rad / sample_s);
            }
        }
        q = next;
    }
    let mut speed = speed_m_s;
    if fastest_rad_s > HARD_MAX_JOINT_SPEED_RAD_S {
        speed = speed.min(peak_m_s * SLOWED_JOINT_SPEED_FRACTION * HARD_MAX_JOINT_SPEED_RAD_S / fastest_rad_s);
    }
    Ok(CheckedMove {
        end: ArmAt {
            tcp_base: *target,
            joints: q,
        },
        speed_m_s: speed,
    })
}

/// Generates the programs of a plan from the recorded home. `approach_gap_m` is the planner's gap
/// between the end of a straight approach and the expected contact; `tokens` gives each program's
/// run token.
pub fn generate(
    plan: &ValidatedPlan,
    config: &ArmConfig,
    calibration: &Calibration,
    approach_gap_m: f64,
    tokens: &mut dyn FnMut() -> i32,
) -> Result<Vec<Program>> {
    generate_from(plan, config, calibration, approach_gap_m, None, tokens)
}

/// Generates the programs of a plan that starts at `start` (where the arm is: the way home), or at
/// the recorded home when `None`; every segment from there is checked as any other.
pub fn generate_from(
    plan: &ValidatedPlan,
    config: &ArmConfig,
    calibration: &Calibration,
    approach_gap_m: f64,
    start: Option<ArmAt>,
    tokens: &mut dyn FnMut() -> i32,
) -> Result<Vec<Program>> {
    let l = &config.limits;
    let travel_v = l.travel_speed_m_s.min(HARD_MAX_TOOL_SPEED_M_S);
    let approach_v = l.approach_speed_m_s.min(HARD_MAX_TOOL_SPEED_M_S);
    let accel = l.accel_m_s2.min(HARD_MAX_TOOL_ACCEL_M_S2);
    let home = ArmAt::home(config);
    let home_tcp_base = home.tcp_base;
    let to_table = |base: &Isometry3<f64>| calibration.base_from_table.inverse() * base;
    let groups: Vec<(Option<usize>, Vec<Command>)> = tool_groups(plan, approach_gap_m, l.press_m)
        .into_iter()
        .map(|g| {
            let commands = g
                .moves
                .into_iter()
                .map(|m| match m {
                    ToolMove::Grip { on } => Command::Vacuum { on },
                    ToolMove::To {
                        tip_in_table,
                        pace,
                        phase,
                    } => Command::MoveL {
                        // The way home ends at the recorded home, not the model's.
                        pose_base: ur_pose(&if phase == Phase::Home {
                            home_tcp_base
                        } else {
                            calibration.base_from_table * tip_in_table
                        }),
                        speed_m_s: match pace {
                            Pace::Travel => travel_v,
                            Pace::Approach => approach_v,
                        },
                        accel_m_s2: accel,
                        phase,
                    },
                })
                .collect();
            (g.action_idx, commands)
        })
        .collect();
    // Check every segment in the base frame (box, envelope, reach, joint speeds); slow a movel
    // whose joints need it.
    let limits = MoveLimits::of(config, calibration)?;
    let from_pose_base = start.map(|a| ur_pose(&a.tcp_base));
    let mut arm = start.unwrap_or(home);
    let mut programs = Vec::with_capacity(groups.len());
    for (index, (action_idx, mut commands)) in groups.into_iter().enumerate() {
        let name = match action_idx {
            Some(a) => format!("srem_action_{a}"),
            None => "srem_home".to_string(),
        };
        let mut path_table_m = vec![to_table(&arm.tcp_base).translation.vector.into()];
        let mut predicted_s = 0.0;
        for (m, c) in commands.iter_mut().enumerate() {
            match c {
                Command::MoveL {
                    pose_base,
                    speed_m_s,
                    accel_m_s2,
                    phase,
                } => {
                    let target = super::frames::pose_from_ur(pose_base);
                    let checked = check_movel(&arm, &target, *speed_m_s, *accel_m_s2, &limits).map_err(|why| {
                        ArmError::path(
                            format!("program {index} ({name}), command {m} (movel, {})", phase_word(*phase)),
                            why,
                        )
                    })?;
                    *speed_m_s = checked.speed_m_s;
                    let length_m = (target.translation.vector - arm.tcp_base.translation.vector).norm();
                    predicted_s += trapezoid_duration_s(length_m, *speed_m_s, *accel_m_s2);
                    path_table_m.push(to_table(&target).translation.vector.into());
                    arm = checked.end;
                }
                Command::Vacuum { .. } => predicted_s += config.vacuum.settle_s,
            }
        }
        let object_id = action_idx
            .and_then(|a| plan.actions().get(a))
            .map(|a| a.object_id.clone());
        let run_token = tokens();
        let script = render(&name, run_token, &commands, config).map_err(|e| ArmError::Script {
            problem: format!("rendering URScript: {e}"),
        })?;
        programs.push(Program {
            common: StepCommon {
                index,
                action_idx,
                object_id,
                path_table_m,
                predicted_s,
            },
            run_token,
            commands,
            script,
            from_pose_base: if index == 0 { from_pose_base } else { None },
        });
    }
    Ok(programs)
}

/// Rest-to-rest trapezoid duration over `distance` at speed `v`, acceleration `a`.
pub fn trapezoid_duration_s(distance: f64, v: f64, a: f64) -> f64 {
    if distance <= 0.0 {
        return 0.0;
    }
    let peak = v.min((distance * a).sqrt());
    let t_acc = peak / a;
    2.0 * t_acc + (distance - peak * t_acc).max(0.0) / peak
}

fn f6(x: f64) -> String {
    // `-0.000000` reads oddly and differs from `0.000000` in goldens.
    let s = format!("{x:.6}");
    if s == "-0.000000" { "0.000000".to_string() } else { s }
}

fn pose_text(p: &[f64; 6]) -> String {
    format!("p[{}]", p.iter().map(|v| f6(*v)).collect::<Vec<_>>().join(", "))
}

fn render(name: &str, run_token: i32, commands: &[Command], config: &ArmConfig) -> Result<String, std::fmt::Error> {
    use std::fmt::Write as _;
    let r = &config.registers;
    let t = &config.tool;
    let v = &config.vacuum;
    let (set_out, get_in) = match v.bank {
        IoBank::Standard => ("set_standard_digital_out", "get_standard_digital_in"),
        IoBank::Tool => ("set_tool_digital_out", "get_tool_digital_in"),
    };
    let mut s = String::new();
    writeln!(s, "def {name}():")?;
    writeln!(s, "  write_output_integer_register({}, 0)", r.progress)?;
    writeln!(s, "  write_output_integer_register({}, {run_token})", r.run_token)?;
    writeln!(
        s,
        "  set_tcp({})",
        pose_text(&[0.0, 0.0, t.tcp_length_m, 0.0, 0.0, 0.0])
    )?;
    writeln!(
        s,
        "  set_payload({}, [{}, {}, {}])",
        f6(t.mass_kg),
        f6(t.cog_m[0]),
        f6(t.cog_m[1]),
        f6(t.cog_m[2])
    )?;
    for (k, c) in commands.iter().enumerate() {
        match c {
            Command::MoveL {
                pose_base,
                speed_m_s,
                accel_m_s2,
                phase,
            } => {
                let v = speed_m_s.min(HARD_MAX_TOOL_SPEED_M_S);
                let a = accel_m_s2.min(HARD_MAX_TOOL_ACCEL_M_S2);
                writeln!(
                    s,
                    "  movel({}, a={}, v={}, r=0)  # {}",
                    pose_text(pose_base),
                    f6(a),
                    f6(v),
                    phase_word(*phase)
                )?;
            }
            Command::Vacuum { on } => {
                let word = if *on { "True" } else { "False" };
                writeln!(s, "  {set_out}({}, {word})", v.output_pin)?;
                writeln!(s, "  sleep({})", f6(v.settle_s))?;
                if let (true, Some(pin)) = (*on, v.sensor_pin) {
                    writeln!(s, "  if not {get_in}({pin}):")?;
                    writeln!(
                        s,
                        "    write_output_integer_register({}, {PROGRESS_NO_VACUUM})",
                        r.progress
                    )?;
                    writeln!(s, "    halt")?;
                    writeln!(s, "  end")?;
                }
            }
        }
        writeln!(s, "  write_output_integer_register({}, {})", r.progress, k + 1)?;
    }
    writeln!(s, "  write_output_integer_register({}, {PROGRESS_DONE})", r.progress)?;
    writeln!(s, "end")?;
    Ok(s)
}

fn phase_word(phase: Phase) -> &'static str {
    match phase {
        Phase::AbovePick => "above pick",
        Phase::ApproachPick => "approach pick",
        Phase::DescendPick => "contact pick",
        Phase::Grip => "grip",
        Phase::Lift => "lift",
        Phase::AbovePlace => "above place",
        Phase::ApproachPlace => "approach place",
        Phase::DescendPlace => "contact place",
        Phase::Release => "release",
        Phase::Retreat => "retreat",
        Phase::Home => "home",
    }
}

#[cfg(test)]
mod tests {
    use expect_test::expect;
    use srem_robot::{HOME_JOINTS, MotionSettings, PickPlaceRequest, plan_pick_places, validate};

    use super::*;
    use crate::config::tests::test_config_text;
    use crate::frames::fit_rigid;

    fn identity_points() -> Vec<([f64; 3], [f64; 3])> {
        [[0.3, -0.4, 0.0], [0.7, -0.4, 0.0], [0.7, 0.4, 0.0]]
            .into_iter()
            .map(|p| (p, p))
            .collect()
    }

    #[test]
    fn a_pick_and_place_renders_to_the_golden_script() {
        let config = ArmConfig::parse(&test_config_text([1, 2, 3], &identity_points(), HOME_JOINTS)).expect("config");
        let calibration = fit_rigid(&identity_points()).expect("fit");
        let request = PickPlaceRequest {
            object_id: "o1".into(),
            pick_xyz_m: [0.45, -0.1, 0.025],
            pick_top_z_m: 0.05,
            pick_yaw_rad: 0.0,
            place_xyz_m: [0.55, 0.1, 0.025],
            place_yaw_rad: 0.0,
            held_height_m: 0.05,
            obstacle_top_z_m: 0.05,
            place_clearance_z_m: 0.0,
        };
        let settings = MotionSettings::default();
        let plan = validate(&plan_pick_places(&HOME_JOINTS, &[request], &settings).expect("plans")).expect("valid");
        let mut next = 1000;
        let programs = generate(&plan, &config, &calibration, settings.approach_gap_m, &mut || {
            next += 1;
            next
        })
        .expect("generates");
        assert_eq!(programs.len(), 2, "one action and the way home");
        expect![[r#"
            def srem_action_0():
              write_output_integer_register(24, 0)
              write_output_integer_register(25, 1001)
              set_tcp(p[0.000000, 0.000000, 0.120000, 0.000000, 0.000000, 0.000000])
              set_payload(0.400000, [0.000000, 0.000000, 0.050000])
              movel(p[0.450000, -0.100000, 0.300000, 1.881587, -2.515797, 0.000000], a=1.200000, v=0.250000, r=0)  # above pick
              write_output_integer_register(24, 1)
              movel(p[0.450000, -0.100000, 0.080000, 1.881587, -2.515797, 0.000000], a=1.200000, v=0.100000, r=0)  # approach pick
              write_output_integer_register(24, 2)
              movel(p[0.450000, -0.100000, 0.047000, 1.881587, -2.515797, 0.000000], a=1.200000, v=0.100000, r=0)  # contact pick
              write_output_integer_register(24, 3)
              set_standard_digital_out(0, True)
              sleep(0.100000)
              if not get_standard_digital_in(1):
                write_output_integer_register(24, -2)
                halt
              end
              write_output_integer_register(24, 4)
              movel(p[0.450000, -0.100000, 0.300000, 1.881587, -2.515797, 0.000000], a=1.200000, v=0.100000, r=0)  # lift
              write_output_integer_register(24, 5)
              movel(p[0.550000, 0.100000, 0.300000, 1.881587, -2.515797, 0.000000], a=1.200000, v=0.250000, r=0)  # above place
              write_output_integer_register(24, 6)
              movel(p[0.550000, 0.100000, 0.080000, 1.881587, -2.515797, 0.000000], a=1.200000, v=0.100000, r=0)  # approach place
              write_output_integer_register(24, 7)
              movel(p[0.550000, 0.100000, 0.047000, 1.881587, -2.515797, 0.000000], a=1.200000, v=0.100000, r=0)  # contact place
              write_output_integer_register(24, 8)
              set_standard_digital_out(0, False)
              sleep(0.100000)
              write_output_integer_register(24, 9)
              movel(p[0.550000, 0.100000, 0.300000, 1.881587, -2.515797, 0.000000], a=1.200000, v=0.100000, r=0)  # retreat
              write_output_integer_register(24, 10)
              write_output_integer_register(24, 999)
            end
        "#]]
        .assert_eq(&programs[0].script);
        assert!(programs[0].common.predicted_s > 1.0);
        assert!(programs[1].script.contains("# home"));
    }

    #[test]
    fn config_speeds_are_capped_again_in_the_text() {
        let mut config =
            ArmConfig::parse(&test_config_text([1, 2, 3], &identity_points(), HOME_JOINTS)).expect("config");
        // A config that slipped past its check still cannot exceed the caps in the script.
        config.limits.travel_speed_m_s = 3.0;
        config.limits.accel_m_s2 = 9.0;
        let commands = [Command::MoveL {
            pose_base: [0.5, 0.0, 0.2, std::f64::consts::PI, 0.0, 0.0],
            speed_m_s: 3.0,
            accel_m_s2: 9.0,
            phase: Phase::AbovePick,
        }];
        let text = render("t", 7, &commands, &config).expect("renders");
        assert!(text.contains("a=1.200000, v=0.250000, r=0"), "{text}");
    }
}
