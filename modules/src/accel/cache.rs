//! `ObjectCache` (the register file of loaded shapes) and the `IdFifo` entries.

use std::cell::{Cell, RefCell};
use std::collections::VecDeque;

use tlm::trace::{Kind, Probe, Value};
use tlm::{Event, SimHandle};

use crate::datapath::DpShape;

/// One cache slot: the object id (load order) and the shape in the datapath's format.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CacheEntry {
    /// Object id, as the host numbered it.
    pub id: u32,
    /// The converted shape.
    pub shape: DpShape,
}

/// The seed's object cache: a register file of `capacity` slots, an index that
/// [`get_next_object`](ObjectCache::get_next_object) advances and [`reset`](ObjectCache::reset)
/// rewinds.
///
/// ```
/// use glam::DVec3;
/// use modules::accel::ObjectCache;
/// use modules::datapath::{Counters, Datapath};
/// use modules::geom::Shape;
/// use modules::Algorithm;
///
/// let dp = Datapath::new("q16.16".parse().unwrap(), Algorithm::Textbook);
/// let s = dp.load_shape(&Shape::Sphere { center: DVec3::Z, radius: 1.0 }, &mut Counters::default());
/// let cache = ObjectCache::new(2, None);
/// cache.load(0, s).unwrap();
/// cache.load(1, s).unwrap();
/// assert!(cache.load(2, s).is_err()); // full: never truncated silently
/// assert_eq!(cache.get_next_object().map(|e| e.id), Some(0));
/// assert_eq!(cache.get_next_object().map(|e| e.id), Some(1));
/// assert_eq!(cache.get_next_object(), None);
/// cache.reset();
/// assert_eq!(cache.get_next_object().map(|e| e.id), Some(0));
/// ```
pub struct ObjectCache {
    capacity: usize,
    slots: RefCell<Vec<CacheEntry>>,
    index: Cell<usize>,
    probe: Option<Probe>,
}

/// A load into a full cache.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CacheFull {
    /// The cache's slots.
    pub capacity: usize,
}

impl ObjectCache {
    /// An empty cache of `capacity` slots; `h` declares the index probe
    /// `top.accel.cache.index`.
    pub fn new(capacity: usize, h: Option<&SimHandle>) -> ObjectCache {
        ObjectCache {
            capacity,
            slots: RefCell::new(Vec::new()),
            index: Cell::new(0),
            probe: h.map(|h| h.probe("top.accel.cache.index", Kind::Int)),
        }
    }
    /// Slots.
    pub fn capacity(&self) -> usize {
        self.capacity
    }
    /// Loaded objects.
    pub fn len(&self) -> usize {
        self.slots.borrow().len()
    }
    /// Whether no object is loaded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Store an object in the next free slot.
    pub fn load(&self, id: u32, shape: DpShape) -> Result<(), CacheFull> {
        let mut s = self.slots.borrow_mut();
        if s.len() >= self.capacity {
            return Err(CacheFull {
                capacity: self.capacity,
            });
        }
        s.push(CacheEntry { id, shape });
        Ok(())
    }
    /// Forget every object (a new scene) and rewind.
    pub fn clear(&self) {
        self.slots.borrow_mut().clear();
        self.reset();
    }
    /// Rewind the index to the first object.
    pub fn reset(&self) {
        self.index.set(0);
        self.record();
    }
    /// The object at the index, advancing it; `None` after the last object.
    #[inline]
    pub fn get_next_object(&self) -> Option<CacheEntry> {
        let i = self.index.get();
        let e = self.slots.borrow().get(i).copied();
        if e.is_some() {
            self.index.set(i + 1);
            self.record();
        }
        e
    }
    /// The object in slot `i`.
    #[inline]
    pub fn entry(&self, i: usize) -> Option<CacheEntry> {
        self.slots.borrow().get(i).copied()
    }
    /// Whether the index is at the last object (the next call returns it) or beyond.
    pub fn at_last(&self) -> bool {
        self.index.get() + 1 >= self.len()
    }
    #[inline]
    fn record(&self) {
        if let Some(p) = &self.probe {
            if p.is_recording() {
                p.set(Value::Int(self.index.get() as i64));
            }
        }
    }
}

/// What the `IdFifo` keeps per test in flight: which ray and object, which path its result
/// comes back on, and whether it is the ray's last.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct IdEntry {
    pub ray_seq: u64,
    pub object: u32,
    pub test: u64,
    pub path: u8,
    pub last: bool,
}

/// The `IdFifo`: the ids of the tests in flight, in issue order. The collector looks at the
/// head when a result comes back and dequeues it then (the seed: "to be later retrieved when
/// the intersect test block returns a result"), so a full IdFifo stops the issue.
pub(crate) struct IdFifo {
    q: RefCell<VecDeque<IdEntry>>,
    capacity: usize,
    data: Event,
    space: Event,
    occupancy: Probe,
}

impl IdFifo {
    pub fn new(h: &SimHandle, name: &str, capacity: usize) -> IdFifo {
        IdFifo {
            q: RefCell::new(VecDeque::with_capacity(capacity)),
            capacity,
            data: Event::new(h, &format!("{name}.data")),
            space: Event::new(h, &format!("{name}.space")),
            occupancy: h.probe(name, Kind::Int),
        }
    }
    fn record(&self) {
        if self.occupancy.is_recording() {
            self.occupancy.set(Value::Int(self.q.borrow().len() as i64));
        }
    }
    /// Enqueue, waiting while full.
    pub async fn push(&self, e: IdEntry) {
        while self.q.borrow().len() >= self.capacity {
            self.space.wait().await;
        }
        self.q.borrow_mut().push_back(e);
        self.record();
        self.data.notify();
    }
    /// The head, waiting while empty.
    pub async fn front(&self) -> IdEntry {
        loop {
            if let Some(&e) = self.q.borrow().front() {
                return e;
            }
            self.data.wait().await;
        }
    }
    /// Dequeue the head.
    pub fn pop(&self) {
        self.q.borrow_mut().pop_front();
        self.record();
        self.space.notify();
    }
}
