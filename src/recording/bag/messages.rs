//! The three ROS message layouts locomap reads, decoded by hand from their two wire formats:
//! ROS 1 serialisation (little-endian, packed, `std_msgs/Header` with a `seq`) and ROS 2's CDR
//! (XCDR1: a 4-byte encapsulation header choosing the byte order, then every primitive aligned to
//! its own size counted from the end of that header; strings carry their NUL).
//!
//! Hand-written because the layouts are fixed and small, and the one CDR crate (`cdr`, serde) is
//! unmaintained since 2021 and allocates every `frame_id`; this reader allocates nothing, which
//! the ≥ 1 M IMU messages/s target needs. Layouts: `sensor_msgs/NavSatFix`, `sensor_msgs/Imu`,
//! `geometry_msgs/TwistWithCovarianceStamped`, `geometry_msgs/TwistStamped` and
//! `nav_msgs/Odometry` (ROS 2 `common_interfaces`, identical in ROS 1 but for the header's `seq`).

/// How a message's bytes are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// ROS 1 serialisation.
    Ros1,
    /// ROS 2 CDR (XCDR1, either byte order, from the encapsulation header).
    Cdr,
}

/// A header stamp: seconds and nanoseconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Stamp {
    /// Seconds (ROS 1: unsigned; ROS 2: signed).
    pub sec: i64,
    /// Nanoseconds within the second.
    pub nsec: u32,
}

impl Stamp {
    /// Seconds as locomap's time column holds them: `sec + nsec · 1e-9`, this exact expression
    /// (the fixture script computes the CSV's time the same way, so both are bitwise equal).
    pub fn seconds(self) -> f64 {
        self.sec as f64 + self.nsec as f64 * 1e-9
    }

    /// Nanoseconds since the epoch.
    pub(crate) fn nanos(self) -> i128 {
        self.sec as i128 * 1_000_000_000 + self.nsec as i128
    }
}

/// `sensor_msgs/NavSatFix`, the fields locomap uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavSatFix {
    /// Header stamp.
    pub stamp: Stamp,
    /// `status.status`: −1 no fix, 0 fix, 1 SBAS, 2 GBAS.
    pub status: i8,
    /// Latitude [deg].
    pub latitude: f64,
    /// Longitude [deg].
    pub longitude: f64,
    /// Altitude [m] (NaN when the receiver has none).
    pub altitude: f64,
}

/// `sensor_msgs/Imu`, the fields locomap uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Imu {
    /// Header stamp.
    pub stamp: Stamp,
    /// Orientation quaternion (x, y, z, w).
    pub orientation: [f64; 4],
    /// `orientation_covariance[0]`: −1 means "no orientation estimate".
    pub orientation_covariance_0: f64,
    /// Angular velocity [rad/s] (x, y, z).
    pub angular_velocity: [f64; 3],
    /// Linear acceleration [m/s²] (x, y, z).
    pub linear_acceleration: [f64; 3],
}

impl Imu {
    /// Roll [rad] of the orientation quaternion (rotation about x, ZYX convention):
    /// `atan2(2(w x + y z), 1 − 2(x² + y²))`, or `None` when the message says it has no
    /// orientation (`orientation_covariance[0] == −1`).
    pub fn roll(&self) -> Option<f64> {
        if self.orientation_covariance_0 == -1.0 {
            return None;
        }
        let [x, y, z, w] = self.orientation;
        Some((2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y)))
    }
}

/// `geometry_msgs/TwistWithCovarianceStamped`, the linear velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Velocity {
    /// Header stamp.
    pub stamp: Stamp,
    /// Linear velocity [m/s] (x, y, z; for a GNSS receiver east, north, up).
    pub linear: [f64; 3],
}

impl Velocity {
    /// Horizontal speed over ground [m/s]: `sqrt(x² + y²)` (not `hypot`, whose rounding differs
    /// between libraries; `sqrt` is correctly rounded everywhere).
    pub fn speed(&self) -> f64 {
        let [x, y, _] = self.linear;
        (x * x + y * y).sqrt()
    }
}

/// Why a message could not be decoded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DecodeError {
    /// The message ends before its layout does.
    Short {
        /// The field being read.
        field: &'static str,
        /// Bytes in the message.
        len: usize,
    },
    /// A CDR encapsulation this reader does not know (only XCDR1 plain, either byte order).
    Encapsulation([u8; 2]),
}

impl std::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DecodeError::Short { field, len } => write!(
                f,
                "the message ends ({len} bytes) before its field `{field}`: it is not of the \
                 topic's declared type, or it is truncated"
            ),
            DecodeError::Encapsulation(e) => write!(
                f,
                "CDR encapsulation {:#04x}{:02x} is not plain CDR (0x0000 big-endian or 0x0001 \
                 little-endian)",
                e[0], e[1]
            ),
        }
    }
}

type Decoded<T> = std::result::Result<T, DecodeError>;

/// Decodes a `sensor_msgs/NavSatFix`.
pub(crate) fn nav_sat_fix(bytes: &[u8], encoding: Encoding) -> Decoded<NavSatFix> {
    let mut r = Reader::new(bytes, encoding)?;
    let stamp = r.header()?;
    let status = r.i8("status.status")?;
    r.u16("status.service")?;
    let latitude = r.f64("latitude")?;
    let longitude = r.f64("longitude")?;
    let altitude = r.f64("altitude")?;
    r.skip_f64s(9, "position_covariance")?;
    r.u8("position_covariance_type")?;
    Ok(NavSatFix {
        stamp,
        status,
        latitude,
        longitude,
        altitude,
    })
}

/// Decodes a `sensor_msgs/Imu`.
pub fn imu(bytes: &[u8], encoding: Encoding) -> Decoded<Imu> {
    let mut r = Reader::new(bytes, encoding)?;
    let stamp = r.header()?;
    let orientation = [
        r.f64("orientation.x")?,
        r.f64("orientation.y")?,
        r.f64("orientation.z")?,
        r.f64("orientation.w")?,
    ];
    let orientation_covariance_0 = r.f64("orientation_covariance")?;
    r.skip_f64s(8, "orientation_covariance")?;
    let angular_velocity = r.vector3("angular_velocity")?;
    r.skip_f64s(9, "angular_velocity_covariance")?;
    let linear_acceleration = r.vector3("linear_acceleration")?;
    r.skip_f64s(9, "linear_acceleration_covariance")?;
    Ok(Imu {
        stamp,
        orientation,
        orientation_covariance_0,
        angular_velocity,
        linear_acceleration,
    })
}

/// Decodes a `geometry_msgs/TwistWithCovarianceStamped`.
pub(crate) fn twist_with_covariance_stamped(bytes: &[u8], encoding: Encoding) -> Decoded<Velocity> {
    let mut r = Reader::new(bytes, encoding)?;
    let stamp = r.header()?;
    let linear = r.vector3("twist.twist.linear")?;
    r.vector3("twist.twist.angular")?;
    r.skip_f64s(36, "twist.covariance")?;
    Ok(Velocity { stamp, linear })
}

/// Decodes a `nav_msgs/Odometry` (a ground robot's wheel odometry, e.g. the Husky's
/// `/husky_velocity_controller/odom`): the twist's linear velocity, in the child frame (x
/// forward). The pose is skipped.
pub fn odometry(bytes: &[u8], encoding: Encoding) -> Decoded<Velocity> {
    let mut r = Reader::new(bytes, encoding)?;
    let stamp = r.header()?;
    r.skip_string("child_frame_id")?;
    r.skip_f64s(3, "pose.pose.position")?;
    r.skip_f64s(4, "pose.pose.orientation")?;
    r.skip_f64s(36, "pose.covariance")?;
    let linear = r.vector3("twist.twist.linear")?;
    r.vector3("twist.twist.angular")?;
    r.skip_f64s(36, "twist.covariance")?;
    Ok(Velocity { stamp, linear })
}

/// Decodes a `geometry_msgs/TwistStamped` (what `nmea_navsat_driver` publishes on `/vel`).
pub(crate) fn twist_stamped(bytes: &[u8], encoding: Encoding) -> Decoded<Velocity> {
    let mut r = Reader::new(bytes, encoding)?;
    let stamp = r.header()?;
    let linear = r.vector3("twist.linear")?;
    r.vector3("twist.angular")?;
    Ok(Velocity { stamp, linear })
}

/// A cursor over one message.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// Where CDR alignment counts from (after the encapsulation header).
    origin: usize,
    encoding: Encoding,
    little_endian: bool,
}

impl<'a> Reader<'a> {
    fn new(bytes: &'a [u8], encoding: Encoding) -> Decoded<Self> {
        let mut r = Reader {
            bytes,
            pos: 0,
            origin: 0,
            encoding,
            little_endian: true,
        };
        if encoding == Encoding::Cdr {
            let head = r.take::<4>("CDR encapsulation header")?;
            r.little_endian = match [head[0], head[1]] {
                [0, 0] => false,
                [0, 1] => true,
                other => return Err(DecodeError::Encapsulation(other)),
            };
            r.origin = 4;
        }
        Ok(r)
    }

    fn take<const N: usize>(&mut self, field: &'static str) -> Decoded<[u8; N]> {
        if self.encoding == Encoding::Cdr && N > 1 {
            let misalign = (self.pos - self.origin) % N;
            if misalign != 0 {
                self.pos += N - misalign;
            }
        }
        let end = self.pos + N;
        let Some(slice) = self.bytes.get(self.pos..end) else {
            return Err(DecodeError::Short {
                field,
                len: self.bytes.len(),
            });
        };
        self.pos = end;
        let mut out = [0u8; N];
        out.copy_from_slice(slice);
        Ok(out)
    }

    fn u8(&mut self, field: &'static str) -> Decoded<u8> {
        Ok(self.take::<1>(field)?[0])
    }

    fn i8(&mut self, field: &'static str) -> Decoded<i8> {
        Ok(self.take::<1>(field)?[0] as i8)
    }

    fn u16(&mut self, field: &'static str) -> Decoded<u16> {
        let b = self.take::<2>(field)?;
        Ok(if self.little_endian {
            u16::from_le_bytes(b)
        } else {
            u16::from_be_bytes(b)
        })
    }

    fn u32(&mut self, field: &'static str) -> Decoded<u32> {
        let b = self.take::<4>(field)?;
        Ok(if self.little_endian {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    }

    fn f64(&mut self, field: &'static str) -> Decoded<f64> {
        let b = self.take::<8>(field)?;
        Ok(if self.little_endian {
            f64::from_le_bytes(b)
        } else {
            f64::from_be_bytes(b)
        })
    }

    fn vector3(&mut self, field: &'static str) -> Decoded<[f64; 3]> {
        Ok([self.f64(field)?, self.f64(field)?, self.f64(field)?])
    }

    fn skip_f64s(&mut self, n: usize, field: &'static str) -> Decoded<()> {
        for _ in 0..n {
            self.f64(field)?;
        }
        Ok(())
    }

    /// `std_msgs/Header`: ROS 1 `seq, stamp (u32 sec, u32 nsec), frame_id`; ROS 2
    /// `stamp (i32 sec, u32 nanosec), frame_id`. The frame id is skipped.
    fn header(&mut self) -> Decoded<Stamp> {
        if self.encoding == Encoding::Ros1 {
            self.u32("header.seq")?;
        }
        let sec_bits = self.u32("header.stamp.sec")?;
        let sec = match self.encoding {
            Encoding::Ros1 => sec_bits as i64,
            Encoding::Cdr => sec_bits as i32 as i64,
        };
        let nsec = self.u32("header.stamp.nanosec")?;
        self.skip_string("header.frame_id")?;
        Ok(Stamp { sec, nsec })
    }

    /// A string (u32 length, then its bytes; CDR's include the NUL), skipped.
    fn skip_string(&mut self, field: &'static str) -> Decoded<()> {
        let len = self.u32(field)? as usize;
        let end = self.pos.checked_add(len).filter(|e| *e <= self.bytes.len());
        let Some(end) = end else {
            return Err(DecodeError::Short {
                field,
                len: self.bytes.len(),
            });
        };
        self.pos = end;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A CDR little-endian NavSatFix laid out by hand from the IDL (offsets after the 4-byte
    /// encapsulation header): stamp 0..8, frame_id length 8..12 and "gps\0" 12..16, status i8 at
    /// 16, service u16 at 18, latitude at 24 (aligned to 8), longitude 32, altitude 40,
    /// covariance 48..120, covariance type 120.
    #[test]
    fn cdr_nav_sat_fix_follows_the_alignment_rules() {
        let mut b = vec![0u8, 1, 0, 0];
        b.extend(1_700_000_000i32.to_le_bytes());
        b.extend(250_000_000u32.to_le_bytes());
        b.extend(4u32.to_le_bytes());
        b.extend(b"gps\0");
        b.push((-1i8) as u8);
        b.push(0xAA); // padding before the u16
        b.extend(1u16.to_le_bytes());
        b.extend([0xAA; 4]); // padding to 8 (offset 20 → 24)
        for v in [47.5f64, 13.25, 800.0] {
            b.extend(v.to_le_bytes());
        }
        b.extend([0u8; 72]);
        b.push(2);
        let m = nav_sat_fix(&b, Encoding::Cdr).unwrap();
        assert_eq!(
            m.stamp,
            Stamp {
                sec: 1_700_000_000,
                nsec: 250_000_000
            }
        );
        assert_eq!(m.status, -1);
        assert_eq!((m.latitude, m.longitude, m.altitude), (47.5, 13.25, 800.0));
        assert_eq!(
            nav_sat_fix(&b[..b.len() - 1], Encoding::Cdr),
            Err(DecodeError::Short {
                field: "position_covariance_type",
                len: b.len() - 1
            })
        );
    }

    /// ROS 1: no alignment, a `seq` first, strings without NUL.
    #[test]
    fn ros1_twist_is_packed() {
        let mut b = Vec::new();
        b.extend(7u32.to_le_bytes());
        b.extend(10u32.to_le_bytes());
        b.extend(5u32.to_le_bytes());
        b.extend(2u32.to_le_bytes());
        b.extend(b"ab");
        for v in [3.0f64, 4.0, 0.5, 0.0, 0.0, 0.0] {
            b.extend(v.to_le_bytes());
        }
        b.extend([0u8; 36 * 8]);
        let v = twist_with_covariance_stamped(&b, Encoding::Ros1).unwrap();
        assert_eq!(v.stamp, Stamp { sec: 10, nsec: 5 });
        assert_eq!(v.speed(), 5.0);
        // Without the covariance it is a TwistStamped; with it, the TwistStamped reader stops
        // early but reads the same velocity.
        let bare = &b[..b.len() - 36 * 8];
        assert_eq!(twist_stamped(bare, Encoding::Ros1).unwrap(), v);
        assert!(twist_with_covariance_stamped(bare, Encoding::Ros1).is_err());
    }

    /// Big-endian CDR flips every primitive; a quaternion of 90° about x gives roll π/2.
    #[test]
    fn cdr_big_endian_imu_and_roll() {
        let mut b = vec![0u8, 0, 0, 0];
        b.extend(3i32.to_be_bytes());
        b.extend(0u32.to_be_bytes());
        b.extend(1u32.to_be_bytes());
        b.push(0);
        b.extend([0u8; 3]); // to offset 12 → 16 (align 8)
        let h = std::f64::consts::FRAC_1_SQRT_2;
        for v in [h, 0.0, 0.0, h] {
            b.extend(v.to_be_bytes());
        }
        b.extend([0u8; 72]);
        for v in [0.1f64, 0.2, 0.3] {
            b.extend(v.to_be_bytes());
        }
        b.extend([0u8; 72]);
        for v in [0.0f64, 0.0, 9.81] {
            b.extend(v.to_be_bytes());
        }
        b.extend([0u8; 72]);
        let m = imu(&b, Encoding::Cdr).unwrap();
        assert_eq!(m.angular_velocity, [0.1, 0.2, 0.3]);
        assert_eq!(m.linear_acceleration, [0.0, 0.0, 9.81]);
        assert!((m.roll().unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let none = Imu {
            orientation_covariance_0: -1.0,
            ..m
        };
        assert_eq!(none.roll(), None);
        assert_eq!(
            imu(&[0, 6, 0, 0], Encoding::Cdr),
            Err(DecodeError::Encapsulation([0, 6]))
        );
    }
}
