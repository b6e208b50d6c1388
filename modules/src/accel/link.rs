//! `Link`: the host-accelerator channel as messages with a size, a latency and a bandwidth.
//!
//! Each direction serialises one message at a time at the link's bandwidth and delivers it
//! `latency` after its last byte left. Message sizes come from the bit-packed format (the
//! seed's testbench packs fixed-point words; see [`MessageSizes`]), padded to 32-bit words.
//!
//! | preset | bandwidth | latency per message | host time per ray | source |
//! |---|---|---|---|---|
//! | `scemi` | 10 MB/s per direction | 2 us | 1 us | PCIe 1.1 x1 of the XUPV5 (250 MB/s per direction after 8b/10b); the seed: Sce-Mi used "under 5%" of it, taken as 4%; latency and host time (pipes, `lexical_cast`, packing) assumed |
//! | `pcie` | 200 MB/s per direction | 0.5 us | 0.1 us | the same x1 link at 80% payload efficiency (TLP headers, assumed); latency and host time assumed |

use crate::arith::signals::{Signal, SignalFormats, TunedFormat};
use std::cell::Cell;
use std::fmt;
use std::rc::Rc;
use std::str::FromStr;

use serde::Serialize;
use tlm::tlm::{BlockingTransport, InitiatorSocket, TargetSocket, Transaction, TransportFuture};
use tlm::trace::{Kind, Probe, Value};
use tlm::{SimHandle, SimTime};

use crate::algorithm::Algorithm;
use crate::arith::format::Format;
use crate::geom::ShapeTag;

/// Which host link to model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LinkPreset {
    /// The seed's Sce-Mi bridge over PCIe.
    Scemi,
    /// A lean PCIe interface.
    Pcie,
}

impl LinkPreset {
    /// `"scemi"` or `"pcie"`.
    pub fn name(self) -> &'static str {
        match self {
            LinkPreset::Scemi => "scemi",
            LinkPreset::Pcie => "pcie",
        }
    }

    /// The link's figures (see the module docs for their sources).
    pub fn params(self) -> LinkParams {
        match self {
            LinkPreset::Scemi => LinkParams {
                name: "scemi",
                bytes_per_s: 10_000_000,
                latency_ns: 2_000,
                host_per_ray_ns: 1_000,
            },
            LinkPreset::Pcie => LinkParams {
                name: "pcie",
                bytes_per_s: 200_000_000,
                latency_ns: 500,
                host_per_ray_ns: 100,
            },
        }
    }
}

impl fmt::Display for LinkPreset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LinkPreset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim() {
            "scemi" => Ok(LinkPreset::Scemi),
            "pcie" => Ok(LinkPreset::Pcie),
            _ => Err(format!("unknown link `{s}` (expected `scemi` or `pcie`)")),
        }
    }
}

impl fmt::Display for LinkParams {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name)
    }
}

impl From<LinkPreset> for LinkParams {
    fn from(p: LinkPreset) -> LinkParams {
        p.params()
    }
}

/// Figures of a link direction (both directions are alike).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct LinkParams {
    /// Design name.
    pub name: &'static str,
    /// Payload bandwidth per direction, bytes per second.
    pub bytes_per_s: u64,
    /// From a message's last byte sent to its delivery, ns.
    pub latency_ns: u64,
    /// Host software time per ray (translation layer, packing) before it is sent, ns.
    pub host_per_ray_ns: u64,
}

impl LinkParams {
    /// [`LinkParams::latency_ns`] as a time.
    pub fn latency(&self) -> SimTime {
        SimTime::from_ns(self.latency_ns)
    }
    /// [`LinkParams::host_per_ray_ns`] as a time.
    pub fn host_per_ray(&self) -> SimTime {
        SimTime::from_ns(self.host_per_ray_ns)
    }
}

/// Message sizes in bits, bit-packed then padded to 32-bit words.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct MessageSizes {
    /// A shape message: shape tag, object id, four words (centre + radius, normal + distance).
    pub shape_bits: u32,
    /// A ray message: six words (origin, direction).
    pub ray_bits: u32,
    /// A result message: hit flag, shape tag, object id, four words (t, point).
    pub result_bits: u32,
    /// A triangle's shape message, for a scene with triangles ([`MessageSizes::with_triangles`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub triangle_bits: Option<u32>,
    /// A camera message (ray generation on the accelerator): 14 words (location, direction,
    /// right, up, image width and height: [`MessageSizes::with_camera`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub camera_bits: Option<u32>,
    /// A row request (ray generation on the accelerator): one 32-bit word, the row.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub row_bits: Option<u32>,
}

impl MessageSizes {
    /// Sizes for `format` and an object id of `id_bits` bits.
    ///
    /// ```
    /// use modules::accel::MessageSizes;
    /// let s = MessageSizes::new("q16.16".parse().unwrap(), 8);
    /// assert_eq!((s.shape_bits, s.ray_bits, s.result_bits), (160, 192, 160));
    /// ```
    pub fn new(format: Format, id_bits: u32) -> MessageSizes {
        let w = format.total_bits();
        let pad = |bits: u32| bits.div_ceil(32) * 32;
        MessageSizes {
            shape_bits: pad(1 + id_bits + 4 * w),
            ray_bits: pad(6 * w),
            result_bits: pad(2 + id_bits + 4 * w),
            triangle_bits: None,
            camera_bits: None,
            row_bits: None,
        }
    }

    /// Sizes with a format per signal group: a shape's words are `shape` (a plane's normal
    /// `normal`), a ray's `origin` and `dir`, a result's `t` and `point`.
    ///
    /// ```
    /// use modules::accel::MessageSizes;
    /// use modules::format::FixedFormat;
    /// use modules::tuning::SignalFormats;
    /// let s = MessageSizes::per_signal(&SignalFormats::uniform(FixedFormat::Q16_16), 8);
    /// assert_eq!(s, MessageSizes::new("q16.16".parse().unwrap(), 8));
    /// ```
    pub fn per_signal(f: &SignalFormats, id_bits: u32) -> MessageSizes {
        let w = |s: Signal| f.get(s).width();
        let pad = |bits: u32| bits.div_ceil(32) * 32;
        let shape = (4 * w(Signal::Shape)).max(3 * w(Signal::Normal) + w(Signal::Shape));
        MessageSizes {
            shape_bits: pad(1 + id_bits + shape),
            ray_bits: pad(3 * w(Signal::Origin) + 3 * w(Signal::Dir)),
            result_bits: pad(2 + id_bits + w(Signal::T) + 3 * w(Signal::Point)),
            triangle_bits: None,
            camera_bits: None,
            row_bits: None,
        }
    }

    /// Sizes for one format or a format per group.
    pub fn of(format: TunedFormat, id_bits: u32) -> MessageSizes {
        match format {
            TunedFormat::Uniform(f) => MessageSizes::new(f, id_bits),
            TunedFormat::Signals(s) => MessageSizes::per_signal(&s, id_bits),
        }
    }

    /// With triangles in the scene (`id_bits` as given to [`MessageSizes::new`], words of
    /// `format`: one format's, or each word its group's width): the shape tag takes two bits
    /// in shape and result messages, and a triangle's message carries its setup: `textbook`
    /// nine vertex words (`shape`), three normal words (`normal`), the distance (`shape`) and
    /// a two-bit dominant axis; `robust` the nine vertex words only. A shape message's four
    /// words and a result's are those of [`MessageSizes::per_signal`].
    ///
    /// ```
    /// use modules::accel::MessageSizes;
    /// use modules::tuning::TunedFormat;
    /// use modules::Algorithm;
    /// let q = TunedFormat::Uniform("q16.16".parse().unwrap());
    /// let s = MessageSizes::of(q, 8).with_triangles(q, 8, Algorithm::Robust);
    /// assert_eq!((s.shape_bits, s.triangle_bits, s.result_bits), (160, Some(320), 160));
    /// ```
    pub fn with_triangles(
        self,
        format: TunedFormat,
        id_bits: u32,
        algorithm: Algorithm,
    ) -> MessageSizes {
        let w = |s: Signal| format.width(s);
        let pad = |bits: u32| bits.div_ceil(32) * 32;
        let words = match algorithm {
            Algorithm::Textbook => 2 + 10 * w(Signal::Shape) + 3 * w(Signal::Normal),
            Algorithm::Robust => 9 * w(Signal::Shape),
        };
        let shape = (4 * w(Signal::Shape)).max(3 * w(Signal::Normal) + w(Signal::Shape));
        let result = w(Signal::T) + 3 * w(Signal::Point);
        MessageSizes {
            shape_bits: pad(2 + id_bits + shape).max(self.shape_bits),
            result_bits: pad(3 + id_bits + result).max(self.result_bits),
            triangle_bits: Some(pad(2 + id_bits + words)),
            ..self
        }
    }

    /// The shape message of a shape of path `tag`.
    #[inline]
    pub fn shape_message_bits(&self, tag: ShapeTag) -> u32 {
        match (tag, self.triangle_bits) {
            (ShapeTag::Triangle, Some(t)) => t,
            _ => self.shape_bits,
        }
    }

    /// With the camera unit's messages (ray generation on the accelerator), words of
    /// `format` (one format's, or each word its group's width): the camera's location
    /// (`origin`), its direction, right and up (`camera`), the image width and height
    /// (`pixel`); a row request is one 32-bit word.
    ///
    /// ```
    /// use modules::accel::MessageSizes;
    /// use modules::tuning::TunedFormat;
    /// let q = TunedFormat::Uniform("q16.16".parse().unwrap());
    /// let s = MessageSizes::of(q, 8).with_camera(q);
    /// assert_eq!((s.camera_bits, s.row_bits), (Some(448), Some(32)));
    /// ```
    pub fn with_camera(self, format: TunedFormat) -> MessageSizes {
        let w = |s: Signal| format.width(s);
        let bits = 3 * w(Signal::Origin) + 9 * w(Signal::Camera) + 2 * w(Signal::Pixel);
        MessageSizes {
            camera_bits: Some(bits.div_ceil(32) * 32),
            row_bits: Some(32),
            ..self
        }
    }
}

/// One direction of the link: serialisation state and counts.
#[derive(Debug)]
pub(crate) struct LinkDir {
    params: LinkParams,
    /// The serialisation time of the last message size sent (sizes repeat: a ray, a result).
    last_ser: Cell<(u32, SimTime)>,
    free: Cell<SimTime>,
    busy_ps: Cell<u64>,
    messages: Cell<u64>,
    bytes: Cell<u64>,
}

impl LinkDir {
    pub fn new(params: LinkParams) -> LinkDir {
        LinkDir {
            params,
            last_ser: Cell::new((u32::MAX, SimTime::ZERO)),
            free: Cell::new(SimTime::ZERO),
            busy_ps: Cell::new(0),
            messages: Cell::new(0),
            bytes: Cell::new(0),
        }
    }

    /// Send a message of `bits` offered at `now`: (last byte sent, delivered).
    pub fn send(&self, now: SimTime, bits: u32) -> (SimTime, SimTime) {
        let bytes = u64::from(bits.div_ceil(8));
        let ser = match self.last_ser.get() {
            (b, ser) if b == bits => ser,
            _ => {
                let bw = self.params.bytes_per_s;
                let ser = SimTime::from_ps((bytes * 1_000_000_000_000).div_ceil(bw));
                self.last_ser.set((bits, ser));
                ser
            }
        };
        let start = now.max(self.free.get());
        let done = start + ser;
        self.free.set(done);
        self.busy_ps.set(self.busy_ps.get() + ser.as_ps());
        self.messages.set(self.messages.get() + 1);
        self.bytes.set(self.bytes.get() + bytes);
        (done, done + self.params.latency())
    }

    pub fn busy(&self) -> SimTime {
        SimTime::from_ps(self.busy_ps.get())
    }
    pub fn messages(&self) -> u64 {
        self.messages.get()
    }
    pub fn bytes(&self) -> u64 {
        self.bytes.get()
    }
}

/// Both directions.
#[derive(Debug)]
pub(crate) struct Link {
    pub sizes: MessageSizes,
    pub down: Rc<LinkDir>,
    pub up: Rc<LinkDir>,
}

impl Link {
    pub fn new(params: LinkParams, sizes: MessageSizes) -> Link {
        Link {
            sizes,
            down: Rc::new(LinkDir::new(params)),
            up: Rc::new(LinkDir::new(params)),
        }
    }

    /// Initiator sockets bound to the two directions' target sockets (`top.link.down`,
    /// `top.link.up`): the host's and the accelerator's.
    pub fn sockets(&self, h: &SimHandle) -> (InitiatorSocket<u32>, InitiatorSocket<u32>) {
        let bind = |name: &str, target: &str, dir: &Rc<LinkDir>| {
            let t = TargetSocket::new(
                target,
                Rc::new(LinkTarget {
                    dir: dir.clone(),
                    h: h.clone(),
                    messages: h.probe(&format!("{target}.messages"), Kind::Int),
                    bytes: h.probe(&format!("{target}.bytes"), Kind::Int),
                }),
            );
            let s = InitiatorSocket::new(name);
            s.bind(&t);
            s
        };
        (
            bind("top.host.link", "top.link.down", &self.down),
            bind("top.accel.link", "top.link.up", &self.up),
        )
    }
}

/// One direction of the link as a TLM target. The payload is the message size in bits; the
/// initiator's `delay` is its local time offset on entry, and on return the time from the
/// kernel's now to the message's delivery (serialisation behind earlier messages, then the
/// latency). Probes `<target>.messages` and `<target>.bytes` record the direction's
/// running counts when a message is offered.
struct LinkTarget {
    dir: Rc<LinkDir>,
    h: SimHandle,
    messages: Probe,
    bytes: Probe,
}

impl BlockingTransport<u32> for LinkTarget {
    fn b_transport<'a>(
        &'a self,
        txn: &'a mut Transaction<u32>,
        delay: &'a mut SimTime,
    ) -> TransportFuture<'a> {
        Box::pin(async move {
            self.b_transport_now(txn, delay);
        })
    }
    /// The link never waits: it books the message on its direction and annotates the
    /// delivery time.
    fn b_transport_now(&self, txn: &mut Transaction<u32>, delay: &mut SimTime) -> bool {
        let now = self.h.now();
        let (_, at) = self.dir.send(now + *delay, txn.payload);
        if self.messages.is_recording() {
            let count = |n: u64| Value::Int(i64::try_from(n).unwrap_or(i64::MAX));
            self.messages.set(count(self.dir.messages()));
            self.bytes.set(count(self.dir.bytes()));
        }
        *delay = at - now;
        txn.set_ok();
        true
    }
}

/// Send a message of `bits` at `now + offset` through `socket`: its delivery time.
pub(crate) async fn transport(
    h: &SimHandle,
    socket: &InitiatorSocket<u32>,
    bits: u32,
    offset: SimTime,
) -> Option<SimTime> {
    let mut txn = Transaction::write(0, bits);
    let mut delay = offset;
    socket.b_transport(&mut txn, &mut delay).await.ok()?;
    txn.is_ok().then(|| h.now() + delay)
}
