//! Detections as the contract's messages: `inference/candidates` and the channel
//! ids of `inference/fields`.

use cell_contract::transform_conversion::isometry_to_transform;
use cell_contract::{FieldChannel, GraspCandidate, GraspCandidates, MessageHeader, MAX_FIELD_CHANNELS};

use crate::detector::WorldCandidate;

/// `candidates` (best first) of the frame `frame_sequence` taken at
/// `frame_stamp_monotonic_ns`, at most the message's 64.
pub fn candidates_message(candidates: &[WorldCandidate], header: MessageHeader, frame_sequence: u64, frame_stamp_monotonic_ns: u64) -> GraspCandidates {
    let mut list = GraspCandidates::new(header, frame_sequence, frame_stamp_monotonic_ns);
    for c in candidates {
        let entry = GraspCandidate::new(
            c.image.pixel,
            c.image.confidence as f64,
            isometry_to_transform(&c.camera_from_grasp),
            isometry_to_transform(&c.world_from_grasp),
            c.depth_measured,
        );
        if !list.push(entry) {
            break;
        }
    }
    list
}

/// The contract's id of a dense output channel named as in the model card.
pub fn field_channel(name: &str) -> Option<FieldChannel> {
    use FieldChannel::*;
    Some(match name {
        "C_sin" => CenterSin,
        "C_cos" => CenterCos,
        "R" => LogDistance,
        "S" => Segmentation,
        "Dx_sin" => RollSin,
        "Dx_cos" => RollCos,
        "Dy_sin" => PitchSin,
        "Dy_cos" => PitchCos,
        "Dz_sin" => YawSin,
        "Dz_cos" => YawCos,
        _ => return None,
    })
}

/// The `channels` array of a fields header for `names` (the dense model's output
/// channels), optionally followed by LocNet's heat map; `None` when a name has no
/// contract id or there are more than [`MAX_FIELD_CHANNELS`].
pub fn field_channel_ids(names: &[&str], with_heat: bool) -> Option<([u32; MAX_FIELD_CHANNELS], u32)> {
    let mut ids = [0u32; MAX_FIELD_CHANNELS];
    let count = names.len() + with_heat as usize;
    if count > MAX_FIELD_CHANNELS {
        return None;
    }
    for (slot, name) in ids.iter_mut().zip(names) {
        *slot = field_channel(name)? as u32;
    }
    if with_heat {
        ids[names.len()] = FieldChannel::Localization as u32;
    }
    Some((ids, count as u32))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_model_channel_has_a_contract_id() {
        for names in [&grasp_inference::contract::DENSE_6DOF_CHANNELS[..], &grasp_inference::contract::DENSE_3DOF_CHANNELS[..]] {
            let (ids, count) = field_channel_ids(names, true).unwrap();
            assert_eq!(count as usize, names.len() + 1);
            assert!(ids[..count as usize].iter().all(|&id| FieldChannel::from_raw(id).is_some()));
            assert_eq!(ids[count as usize - 1], FieldChannel::Localization as u32);
        }
        assert!(field_channel_ids(&["C_sin", "Q"], false).is_none());
    }
}
