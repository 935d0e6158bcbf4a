//! Checkpoints of a compression test: a test resumed from one records and
//! ends bitwise as one never stopped; a damaged checkpoint, one of another
//! version and one of another test are refused; arbitrary bytes never make
//! the reader panic.

use proptest::prelude::*;
use snow_lab::checkpoint::{decode, encode, CheckpointError, FORMAT_VERSION, MAGIC};
use snow_lab::laws::CALIBRATED_NECK_STRENGTH;
use snow_lab::rig::compression::{
    prepare, run_resumable, CompressionCheckpoint, CompressionRecord, CompressionResult, CompressionSpec, OnInertia,
};
use snow_lab::sample::SampleSpec;

/// The reduced grown sample at 4.6e-5 1/s, so that creep, sintering and
/// bond formation all act, with the slow laws looked at every 3rd step
/// (their clocks are part of the state).
fn slow_test() -> CompressionSpec {
    CompressionSpec {
        sample: SampleSpec::reduced_grown(),
        strain_rate: 4.6e-5,
        bond_strength: CALIBRATED_NECK_STRENGTH,
        final_strain: 0.0015,
        records: 24,
        slow_law_interval: 3,
        on_inertia: OnInertia::Warn,
        ..CompressionSpec::default()
    }
}

/// Runs `spec` from its start, or from `from`, keeping the encoded
/// checkpoint of each record and the grains' positions at the end.
fn run_from(
    spec: &CompressionSpec,
    from: Option<CompressionCheckpoint>,
) -> (CompressionResult, Vec<Vec<u8>>, Vec<[f64; 3]>) {
    let laws = spec.snow_laws().bundle().expect("the snow laws");
    let rig = prepare(spec, &laws).expect("the rig");
    let mut saved = Vec::new();
    let mut end = Vec::new();
    let total = snow_lab::rig::compression::record_count(spec);
    let mut observe = |rig: &snow_lab::rig::compression::Rig, _: &CompressionRecord| {
        end = rig.sim.particles().position.iter().map(|x| x.to_array()).collect();
        Ok(())
    };
    let mut save = |now: &snow_lab::rig::compression::Resumable<'_>| {
        assert_eq!(now.finished(), now.records().len() == total);
        saved.push(encode(&now.checkpoint())?);
        Ok(())
    };
    let result = run_resumable(spec, &laws, rig, from, &mut observe, &mut save).expect("the test runs");
    (result, saved, end)
}

/// The summary without its wall-clock time, which measures the machine.
fn summary_text(result: &CompressionResult) -> String {
    let mut s = result.summary.clone();
    s.wall_time_s = 0.0;
    format!("{s:?}")
}

/// Every record, every field of the summary but the wall time and every
/// grain position of a test resumed at its 9th record are bitwise those of
/// the test never stopped; so they are resumed at the last record (the
/// checkpoint a finished run leaves).
#[test]
fn a_resumed_test_is_bitwise_the_test_never_stopped() {
    let spec = slow_test();
    let (whole, saved, end) = run_from(&spec, None);
    assert_eq!(saved.len(), whole.records.len());
    assert!(whole.summary.broken_bonds + whole.records.last().map_or(0, |r| r.formed_bonds) > 0);
    for at in [8, saved.len() - 1] {
        let checkpoint: CompressionCheckpoint = decode(&saved[at]).expect("the checkpoint reads");
        assert_eq!(checkpoint.records().len(), at + 1);
        let (resumed, _, resumed_end) = run_from(&spec, Some(checkpoint));
        assert_eq!(resumed.records.len(), whole.records.len());
        for (a, b) in resumed.records.iter().zip(&whole.records) {
            assert_eq!(format!("{a:?}"), format!("{b:?}"));
            assert_eq!(a.stress_pa.to_bits(), b.stress_pa.to_bits());
        }
        assert_eq!(summary_text(&resumed), summary_text(&whole));
        if at + 1 < saved.len() {
            assert!(resumed_end == end, "grain positions at the end differ");
        }
    }
}

/// A truncated checkpoint, one with a flipped bit in its payload, one of
/// another format version and a file that is none are refused, each with
/// its reason; a checkpoint of another test (another seed) is refused by
/// the test.
#[test]
fn damaged_and_foreign_checkpoints_are_refused() {
    let spec = CompressionSpec {
        final_strain: 2e-4,
        records: 4,
        ..slow_test()
    };
    let (_, saved, _) = run_from(&spec, None);
    let good = &saved[1];
    let read = |bytes: &[u8]| decode::<CompressionCheckpoint>(bytes).map(|_| ());
    assert!(read(good).is_ok());
    let truncated = &good[..good.len() - 100];
    assert!(
        matches!(read(truncated), Err(CheckpointError::Length { .. })),
        "{:?}",
        read(truncated)
    );
    let mut flipped = good.clone();
    let k = flipped.len() - 1000;
    flipped[k] ^= 0x10;
    assert!(
        matches!(read(&flipped), Err(CheckpointError::Checksum { .. })),
        "{:?}",
        read(&flipped)
    );
    let mut other = good.clone();
    other[MAGIC.len()..MAGIC.len() + 4].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    assert!(
        matches!(read(&other), Err(CheckpointError::Version { .. })),
        "{:?}",
        read(&other)
    );
    assert!(matches!(
        read(b"stress,strain\n1,2\n"),
        Err(CheckpointError::NotACheckpoint)
    ));
    let foreign = CompressionSpec {
        sample: SampleSpec { seed: 7, ..spec.sample },
        ..spec.clone()
    };
    let laws = foreign.snow_laws().bundle().expect("the snow laws");
    let rig = prepare(&foreign, &laws).expect("the rig");
    let checkpoint = decode(good).expect("the checkpoint reads");
    let refused = run_resumable(&foreign, &laws, rig, Some(checkpoint), &mut |_, _| Ok(()), &mut |_| {
        Ok(())
    });
    let message = refused.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(
        message.contains("does not fit") || message.contains("not of this test"),
        "{message}"
    );
}

/// The finished checkpoint of a short test, encoded once for the fuzz test.
fn finished_checkpoint() -> &'static Vec<u8> {
    static BYTES: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    BYTES.get_or_init(|| {
        let spec = CompressionSpec {
            final_strain: 1e-4,
            records: 2,
            ..slow_test()
        };
        let (_, saved, _) = run_from(&spec, None);
        saved.last().cloned().expect("a checkpoint")
    })
}

/// Re-seals `payload` with the header and checksum of `good`, so that it
/// reaches the decoder.
fn sealed(good: &[u8], payload: &[u8]) -> Vec<u8> {
    let mut out = good[..payload_start(good) - 12].to_vec();
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast_hash(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// Where the payload of a checkpoint file starts.
fn payload_start(bytes: &[u8]) -> usize {
    let version_len = u16::from_le_bytes([bytes[12], bytes[13]]) as usize;
    14 + version_len + 12
}

/// CRC-32 (IEEE, reflected, polynomial 0xEDB88320), bit by bit.
fn crc32fast_hash(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Arbitrary bytes, and arbitrary bytes after a valid header, are
    /// refused without a panic.
    #[test]
    fn the_reader_never_panics_on_arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..2048)) {
        prop_assert!(decode::<CompressionCheckpoint>(&bytes).is_err());
        let good = finished_checkpoint();
        let mut headed = good[..payload_start(good)].to_vec();
        headed.extend_from_slice(&bytes);
        prop_assert!(decode::<CompressionCheckpoint>(&headed).is_err());
    }

    /// A checkpoint with bytes of its payload changed and its checksum
    /// made to match reads or is refused, and a test resumed from what
    /// reads ends or is refused, never panics.
    #[test]
    fn a_resealed_damaged_payload_never_panics(
        changes in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
    ) {
        let good = finished_checkpoint();
        let mut payload = good[payload_start(good)..].to_vec();
        for (at, byte) in changes {
            let k = at.index(payload.len());
            payload[k] = byte;
        }
        if truncate {
            payload.truncate(cut.index(payload.len()));
        }
        let bytes = sealed(good, &payload);
        if let Ok(checkpoint) = decode::<CompressionCheckpoint>(&bytes) {
            let spec = CompressionSpec { final_strain: 1e-4, records: 2, ..slow_test() };
            let laws = spec.snow_laws().bundle().expect("the snow laws");
            let rig = prepare(&spec, &laws).expect("the rig");
            let _ = run_resumable(&spec, &laws, rig, Some(checkpoint), &mut |_, _| Ok(()), &mut |_| Ok(()));
        }
    }
}

/// The CRC-32 of the test agrees with the writer's on a check value
/// (the standard check of CRC-32/ISO-HDLC: "123456789" → 0xCBF43926).
#[test]
fn the_checksum_is_crc32() {
    assert_eq!(crc32fast_hash(b"123456789"), 0xCBF4_3926);
    let good = finished_checkpoint();
    let start = payload_start(good);
    let stored = u32::from_le_bytes([good[start - 4], good[start - 3], good[start - 2], good[start - 1]]);
    assert_eq!(stored, crc32fast_hash(&good[start..]));
}

/// A checkpoint written to a file (streamed, its length and checksum
/// filled in after the payload) holds the bytes `encode` makes, and reads
/// back.
#[test]
fn a_written_checkpoint_is_the_encoded_one() {
    let good = finished_checkpoint();
    let checkpoint: CompressionCheckpoint = decode(good).expect("reads");
    let path = std::env::temp_dir().join(format!("snow-lab-checkpoint-{}.bin", std::process::id()));
    snow_lab::checkpoint::write(&path, &checkpoint).expect("written");
    let bytes = std::fs::read(&path).expect("readable");
    assert!(&bytes == good, "{} bytes written, {} encoded", bytes.len(), good.len());
    let back: CompressionCheckpoint = snow_lab::checkpoint::read(&path).expect("reads back");
    assert_eq!(back.records().len(), checkpoint.records().len());
    let _ = std::fs::remove_file(&path);
}
