//! The chosen topics of a bag turned into locomap's GNSS and IMU streams: topic choice, the
//! decoding pass, dropped fixes, stamp lags, the receiver speed matched to the fixes, and the
//! same column checks as a CSV pair (`recording::gnss_from_columns` / `imu_from_columns`).

use super::messages::{self, DecodeError, Encoding};
use super::{Bag, BagReport, BagStreams, BagTopics, TopicInfo};
use crate::error::{Error, Result};
use crate::recording::{Place, gnss_from_columns, imu_from_columns};

/// Header stamps further than this from the bag's receive time get a warning [s].
pub const STAMP_LAG_WARN_S: f64 = 0.5;

const NAV_SAT_FIX: &str = "sensor_msgs/NavSatFix";
const IMU: &str = "sensor_msgs/Imu";
const TWIST_COV: &str = "geometry_msgs/TwistWithCovarianceStamped";
const TWIST: &str = "geometry_msgs/TwistStamped";
/// Wheel odometry: read only when named (`--velocity-topic`), into the wheel speed, never the
/// receiver's speed.
const ODOMETRY: &str = "nav_msgs/Odometry";

/// Reads the GNSS and IMU streams (and the receiver's speed) of a bag.
pub fn read(bag: &Bag, topics: &BagTopics, gap_periods: f64) -> Result<BagStreams> {
    let chosen = choose_topics(bag, topics)?;
    let decoded = decode(bag, &chosen)?;
    let mut report = BagReport::default();
    for (role, t) in [("gnss", &chosen.gnss), ("imu", &chosen.imu)]
        .into_iter()
        .chain(chosen.velocity.iter().map(|v| ("velocity", v)))
    {
        report
            .topics
            .push((role.to_string(), t.name.clone(), t.msg_type.clone()));
    }
    for (k, t) in chosen.all().enumerate() {
        let (name, lag) = (&t.name, decoded.lags[k]);
        report.max_stamp_lag_s.push((name.to_string(), lag));
        if lag > STAMP_LAG_WARN_S {
            report.warnings.push(format!(
                "topic `{name}`: header stamps differ from the bag's receive times by up to \
                 {lag:.3} s (more than {STAMP_LAG_WARN_S} s); locomap uses the header stamps"
            ));
        }
    }
    let gnss = gnss_stream(bag, &chosen, &decoded, gap_periods, &mut report)?;
    let imu = imu_stream(bag, &chosen.imu, &decoded.imus, gap_periods)?;
    Ok(BagStreams { gnss, imu, report })
}

/// The topics read: GNSS, IMU and (when named or unambiguous) a velocity topic.
struct Chosen {
    gnss: TopicInfo,
    imu: TopicInfo,
    velocity: Option<TopicInfo>,
}

impl Chosen {
    /// The topics in decoding order (GNSS, IMU, velocity).
    fn all(&self) -> impl Iterator<Item = &TopicInfo> {
        [&self.gnss, &self.imu].into_iter().chain(&self.velocity)
    }

    fn velocity_type(&self) -> Option<String> {
        self.velocity.as_ref().map(|v| v.short_type())
    }
}

/// Chooses the topics (named, or the only one of their type); a chosen topic without
/// messages is refused.
fn choose_topics(bag: &Bag, topics: &BagTopics) -> Result<Chosen> {
    let list = bag.topics()?;
    let gnss = choose(
        bag,
        &list,
        topics.gnss.as_deref(),
        &[NAV_SAT_FIX],
        "--gnss-topic",
    )?;
    let imu = choose(bag, &list, topics.imu.as_deref(), &[IMU], "--imu-topic")?;
    let velocity = match &topics.velocity {
        Some(v) => Some(choose(
            bag,
            &list,
            Some(v),
            &[TWIST_COV, TWIST, ODOMETRY],
            "--velocity-topic",
        )?),
        // The only velocity topic with covariance, else the only one without.
        None => [TWIST_COV, TWIST].iter().find_map(|ty| {
            let of_type: Vec<&TopicInfo> = list.iter().filter(|t| t.short_type() == *ty).collect();
            (of_type.len() == 1).then(|| of_type[0].clone())
        }),
    };
    let chosen = Chosen {
        gnss,
        imu,
        velocity,
    };
    if let Some(t) = chosen.all().find(|t| t.count == 0) {
        return Err(Error::input(
            &bag.path,
            format!("topic `{}`", t.name),
            "has no messages".to_string(),
        ));
    }
    Ok(chosen)
}

/// The chosen topics' messages, decoded, with their message numbers.
struct Decoded {
    fixes: Vec<(usize, messages::NavSatFix)>,
    imus: Vec<(usize, messages::Imu)>,
    velocities: Vec<messages::Velocity>,
    /// The largest |header stamp − receive time| per topic [s].
    lags: [f64; 3],
}

/// One pass over the bag decoding the chosen topics.
fn decode(bag: &Bag, chosen: &Chosen) -> Result<Decoded> {
    let wanted: Vec<&str> = chosen.all().map(|t| t.name.as_str()).collect();
    let encodings: Vec<Encoding> = chosen.all().map(|t| t.encoding).collect();
    let velocity_type = chosen.velocity_type();
    let velocity_stamped_only = velocity_type.as_deref() == Some(TWIST);
    let odometry = velocity_type.as_deref() == Some(ODOMETRY);
    let mut out = Decoded {
        fixes: Vec::with_capacity(chosen.gnss.count as usize),
        imus: Vec::with_capacity(chosen.imu.count as usize),
        velocities: Vec::new(),
        lags: [0.0; 3],
    };
    let mut counts = [0usize; 3];
    bag.for_each(&wanted, &mut |k, bag_ns, bytes| {
        let index = counts[k];
        counts[k] += 1;
        let fail = |e: DecodeError| {
            Error::input(
                &bag.path,
                format!("topic `{}`, message {}", wanted[k], index + 1),
                e.to_string(),
            )
        };
        let stamp = match k {
            0 => {
                let m = messages::nav_sat_fix(bytes, encodings[0]).map_err(fail)?;
                out.fixes.push((index, m));
                m.stamp
            }
            1 => {
                let m = messages::imu(bytes, encodings[1]).map_err(fail)?;
                out.imus.push((index, m));
                m.stamp
            }
            _ => {
                let m = if odometry {
                    messages::odometry(bytes, encodings[2])
                } else if velocity_stamped_only {
                    messages::twist_stamped(bytes, encodings[2])
                } else {
                    messages::twist_with_covariance_stamped(bytes, encodings[2])
                }
                .map_err(fail)?;
                out.velocities.push(m);
                m.stamp
            }
        };
        let lag = (stamp.nanos() - bag_ns as i128).unsigned_abs() as f64 * 1e-9;
        out.lags[k] = out.lags[k].max(lag);
        Ok(())
    })?;
    Ok(out)
}

/// The GNSS stream: fixes without a fix or without a finite position dropped (counted in the
/// report), the message numbers kept for messages, the velocity topic's speed matched.
fn gnss_stream(
    bag: &Bag,
    chosen: &Chosen,
    decoded: &Decoded,
    gap_periods: f64,
    report: &mut BagReport,
) -> Result<crate::recording::Gnss> {
    let fixes = &decoded.fixes;
    let mut index = Vec::with_capacity(fixes.len());
    let (mut t, mut lat, mut lon, mut alt) = (vec![], vec![], vec![], vec![]);
    let mut fix_stamps = Vec::with_capacity(fixes.len());
    for (i, m) in fixes {
        if m.status < 0 {
            report.fixes_without_fix += 1;
            continue;
        }
        if !(m.latitude.is_finite() && m.longitude.is_finite() && m.altitude.is_finite()) {
            report.fixes_not_finite += 1;
            continue;
        }
        index.push(*i);
        fix_stamps.push(m.stamp);
        t.push(m.stamp.seconds());
        lat.push(m.latitude);
        lon.push(m.longitude);
        alt.push(m.altitude);
    }
    let speed = chosen.velocity.as_ref().and_then(|v| {
        let s = speeds_at(&fix_stamps, &decoded.velocities);
        if s.is_none() {
            report.warnings.push(format!(
                "topic `{}`: not every fix has a velocity message within half a GNSS period, so \
                 its speed is left out",
                v.name
            ));
        }
        s
    });
    // Wheel speed is not ground speed (it overstates it where wheels slip): its own column.
    let (speed, wheel_speed) = if chosen.velocity_type().as_deref() == Some(ODOMETRY) {
        (None, speed)
    } else {
        (speed, None)
    };
    let gnss_place = Place::Topic {
        topic: &chosen.gnss.name,
        index: &index,
    };
    gnss_from_columns(
        &bag.path,
        &gnss_place,
        [t, lat, lon, alt],
        [speed, wheel_speed],
        gap_periods,
    )
}

/// The IMU stream (roll where every message carries an orientation).
fn imu_stream(
    bag: &Bag,
    topic: &TopicInfo,
    imus: &[(usize, messages::Imu)],
    gap_periods: f64,
) -> Result<crate::recording::Imu> {
    let imu_index: Vec<usize> = imus.iter().map(|(i, _)| *i).collect();
    let mut cols: [Vec<f64>; 7] = Default::default();
    for c in &mut cols {
        c.reserve_exact(imus.len());
    }
    let with_roll = imus.iter().all(|(_, m)| m.roll().is_some());
    let mut roll = Vec::with_capacity(if with_roll { imus.len() } else { 0 });
    for (_, m) in imus {
        let [gx, gy, gz] = m.angular_velocity;
        let [ax, ay, az] = m.linear_acceleration;
        for (c, v) in cols
            .iter_mut()
            .zip([m.stamp.seconds(), gx, gy, gz, ax, ay, az])
        {
            c.push(v);
        }
        if let (true, Some(r)) = (with_roll, m.roll()) {
            roll.push(r);
        }
    }
    let imu_place = Place::Topic {
        topic: &topic.name,
        index: &imu_index,
    };
    imu_from_columns(
        &bag.path,
        &imu_place,
        cols,
        with_roll.then_some(roll),
        gap_periods,
    )
}

/// The topic of a type in `want` to read: the one named (which must have such a type) or the
/// only one of the first type.
fn choose(
    bag: &Bag,
    list: &[TopicInfo],
    named: Option<&str>,
    want: &[&str],
    flag: &str,
) -> Result<TopicInfo> {
    let want_type = want.join(" or ");
    if let Some(name) = named {
        let Some(t) = list.iter().find(|t| t.name == name) else {
            return Err(Error::input(
                &bag.path,
                format!("topic `{name}`"),
                format!("is not in the bag; its topics: {}", topic_names(list)),
            ));
        };
        if !want.contains(&t.short_type().as_str()) {
            return Err(Error::input(
                &bag.path,
                format!("topic `{name}`"),
                format!(
                    "carries {}, not {want_type}; choose the topic with {flag}",
                    t.msg_type
                ),
            ));
        }
        return Ok(t.clone());
    }
    let of_type: Vec<&TopicInfo> = list.iter().filter(|t| t.short_type() == want[0]).collect();
    match of_type.as_slice() {
        [one] => Ok((*one).clone()),
        [] => Err(Error::input(
            &bag.path,
            "its topics",
            format!(
                "none carries {want_type}; its topics: {}",
                topic_names(list)
            ),
        )),
        many => Err(Error::input(
            &bag.path,
            "its topics",
            format!(
                "{} topics carry {want_type} ({}); choose one with {flag}",
                many.len(),
                many.iter()
                    .map(|t| format!("`{}`", t.name))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )),
    }
}

fn topic_names(list: &[TopicInfo]) -> String {
    if list.is_empty() {
        return "none".into();
    }
    list.iter()
        .map(|t| format!("`{}` ({})", t.name, t.msg_type))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The receiver speed at each fix: the velocity message with the nearest stamp, when it lies
/// within half the median fix period (None when a fix has none). Velocities are in bag order.
fn speeds_at(
    fix_stamps: &[messages::Stamp],
    velocities: &[messages::Velocity],
) -> Option<Vec<f64>> {
    if fix_stamps.len() < 2 || velocities.is_empty() {
        return None;
    }
    let mut v: Vec<(i128, f64)> = velocities
        .iter()
        .map(|m| (m.stamp.nanos(), m.speed()))
        .collect();
    v.sort_by_key(|(t, _)| *t);
    let mut steps: Vec<i128> = fix_stamps
        .windows(2)
        .map(|w| w[1].nanos() - w[0].nanos())
        .collect();
    let mid = steps.len() / 2;
    let half_period = *steps.select_nth_unstable(mid).1 / 2;
    fix_stamps
        .iter()
        .map(|s| {
            let t = s.nanos();
            let i = v.partition_point(|(tv, _)| *tv < t);
            [i.checked_sub(1), Some(i)]
                .into_iter()
                .flatten()
                .filter_map(|j| v.get(j))
                .min_by_key(|(tv, _)| (tv - t).abs())
                .filter(|(tv, _)| (tv - t).abs() <= half_period)
                .map(|(_, speed)| *speed)
        })
        .collect()
}
