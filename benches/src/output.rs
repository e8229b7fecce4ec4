//! The results as a table for people and one JSON line for tools.

use serde::Serialize;
use serde_json::{json, Value};

use crate::machine::Machine;
use crate::wire::HEADER_LEN;
use crate::{CaseResult, HandoffConfig, Summary, Transport};

pub struct RunOutput<'a> {
    pub machine: &'a Machine,
    pub command: &'a str,
    pub date_utc: &'a str,
    pub config: &'a HandoffConfig,
    pub results: &'a [CaseResult],
}

#[derive(Debug, Clone, Serialize)]
pub struct Ratio {
    pub size: String,
    pub payload_bytes: usize,
    /// Against the event-woken subscriber (how the cell's consumers wait).
    pub uds_median_over_iceoryx2_median: Option<f64>,
    /// Against the busy-polling subscriber (the transport alone).
    pub uds_median_over_iceoryx2_poll_median: Option<f64>,
}

impl RunOutput<'_> {
    /// UDS median / iceoryx2 median (event-woken and busy-polling) for each size
    /// measured over UDS and at least one iceoryx2 variant.
    pub fn ratios(&self) -> Vec<Ratio> {
        let median = |bytes: usize, t: Transport| {
            self.results
                .iter()
                .find(|r| r.case.payload_bytes() == bytes && r.transport == t)
                .map(|r| r.summary.median_us)
                .filter(|m| *m > 0.0)
        };
        let mut ratios: Vec<Ratio> = Vec::new();
        for r in self.results {
            let bytes = r.case.payload_bytes();
            if ratios.iter().any(|x| x.payload_bytes == bytes) {
                continue;
            }
            let Some(uds) = median(bytes, Transport::Uds) else { continue };
            let event = median(bytes, Transport::Iceoryx2).map(|iox| uds / iox);
            let poll = median(bytes, Transport::Iceoryx2Poll).map(|iox| uds / iox);
            if event.is_some() || poll.is_some() {
                ratios.push(Ratio {
                    size: r.case.label.into(),
                    payload_bytes: bytes,
                    uds_median_over_iceoryx2_median: event,
                    uds_median_over_iceoryx2_poll_median: poll,
                });
            }
        }
        ratios
    }

    pub fn table(&self) -> String {
        let c = self.config;
        let mut s = String::new();
        s += "frame_handoff: two-process frame hand-off latency (publish -> subscriber holds the frame)\n";
        s += &format!("machine:  {}\n", self.machine.describe());
        s += &format!("date:     {}\n", self.date_utc);
        s += &format!("command:  {}\n", self.command);
        s += &format!(
            "messages: {} per case, one every {} ms, after {} warm-up messages (discarded)\n",
            c.messages,
            c.period.as_millis(),
            c.warmup
        );
        s += "iceoryx2: stamp just before send() -> subscriber, woken by the iceoryx2 event (WaitSet), holds the validated FrameView\n";
        s += "iceoryx2-poll: the same, the subscriber busy-polling receive() instead of sleeping\n";
        s += &format!(
            "uds:      stamp just before the first write() -> child has read the last byte ({HEADER_LEN}-byte FrameHeader + payload)\n"
        );
        s += "woken:    iceoryx2: the WaitSet ran the frame-event callback; uds: the header (first bytes) was read\n\n";
        s += &format!(
            "{:<9} {:>13} {:>10} {:<13} {:>10} {:>10} {:>10} {:>10} {:>17}\n",
            "size",
            "payload B",
            "layout",
            "transport",
            "median us",
            "p99 us",
            "max us",
            "woken us",
            "uds/iox2 ev/poll"
        );
        let ratios = self.ratios();
        for r in self.results {
            let ratio = match r.transport {
                Transport::Uds => ratios
                    .iter()
                    .find(|x| x.payload_bytes == r.case.payload_bytes())
                    .map_or(String::new(), |x| {
                        let shown = |v: Option<f64>| v.map_or("-".to_owned(), |v| format!("{v:.1}x"));
                        format!(
                            "{} / {}",
                            shown(x.uds_median_over_iceoryx2_median),
                            shown(x.uds_median_over_iceoryx2_poll_median)
                        )
                    }),
                Transport::Iceoryx2 | Transport::Iceoryx2Poll => String::new(),
            };
            s += &format!(
                "{:<9} {:>13} {:>10} {:<13} {:>10.1} {:>10.1} {:>10.1} {:>10.1} {:>17}\n",
                r.case.label,
                r.case.payload_bytes(),
                r.case.dimensions(),
                r.transport.name(),
                r.summary.median_us,
                r.summary.p99_us,
                r.summary.max_us,
                r.woken.median_us,
                ratio
            );
        }
        let sends: Vec<_> = self
            .results
            .iter()
            .filter_map(|r| r.publisher_side.and_then(|p| p.send).map(|x| (r, x)))
            .collect();
        if !sends.is_empty() {
            s += "\niceoryx2 send() on the publisher (part of the latency above):\n";
            for (r, x) in sends {
                s += &format!(
                    "{:<9} {:>13} {:<13}  median {:>6.1} us  p99 {:>6.1} us\n",
                    r.case.label,
                    r.case.payload_bytes(),
                    r.transport.name(),
                    x.median_us,
                    x.p99_us
                );
            }
        }
        s
    }

    pub fn json(&self) -> Value {
        let results: Vec<_> = self.results.iter().map(result_json).collect();
        let ratios: Vec<_> = self
            .ratios()
            .into_iter()
            .map(|r| {
                json!({
                    "size": r.size,
                    "payload_bytes": r.payload_bytes,
                    "uds_median_over_iceoryx2_median": r.uds_median_over_iceoryx2_median.map(round3),
                    "uds_median_over_iceoryx2_poll_median": r.uds_median_over_iceoryx2_poll_median.map(round3),
                })
            })
            .collect();
        json!({
            "machine": self.machine,
            "command": self.command,
            "date_utc": self.date_utc,
            "messages": self.config.messages,
            "warmup": self.config.warmup,
            "period_ms": self.config.period.as_secs_f64() * 1000.0,
            "uds_header_bytes": HEADER_LEN,
            "results": results,
            "ratios": ratios,
        })
    }
}

fn result_json(r: &CaseResult) -> Value {
    let mut v = json!({
        "size": r.case.label,
        "width": r.case.layout.width,
        "height": r.case.layout.height,
        "payload_bytes": r.case.payload_bytes(),
        "transport": r.transport.name(),
        "messages": r.summary.count,
        "median_us": round3(r.summary.median_us),
        "p99_us": round3(r.summary.p99_us),
        "max_us": round3(r.summary.max_us),
        "min_us": round3(r.summary.min_us),
        "woken": summary_json(Some(r.woken)),
    });
    if let Some(p) = r.publisher_side {
        v["publisher_send"] = summary_json(p.send);
        // notify() returns late when the woken child preempts the publisher on its
        // CPU, so it is kept for diagnosis only.
        v["publisher_notify"] = summary_json(p.notify);
    }
    v
}

fn summary_json(s: Option<Summary>) -> Value {
    s.map_or(Value::Null, |s| {
        json!({"median_us": round3(s.median_us), "p99_us": round3(s.p99_us), "max_us": round3(s.max_us)})
    })
}

fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}
