//! The CSV recording readers (GNSS, IMU, interventions) on arbitrary bytes: errors, never panics.
#![no_main]
use libfuzzer_sys::fuzz_target;
use locomap::recording::{ReadOptions, read_gnss, read_imu, read_interventions};
mod common;

fuzz_target!(|data: &[u8]| {
    let opts = ReadOptions::default();
    let gnss = common::input_file("gnss.csv", data);
    let _ = read_gnss(&gnss, &opts, 3.0);
    let imu = common::input_file("imu.csv", data);
    let _ = read_imu(&imu, &opts, 3.0);
    let iv = common::input_file("interventions.csv", data);
    let _ = read_interventions(&iv, &opts);
});
