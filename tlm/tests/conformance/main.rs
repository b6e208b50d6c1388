//! SystemC regression tests ported to this kernel: each test rebuilds an upstream test of the
//! SystemC reference implementation (`tests/` folder) with this crate's API, prints what the
//! C++ test prints, and compares the log with the upstream golden log ([`harness`]).

mod harness;

mod communication_sc_buffer;
mod communication_sc_clock;
mod communication_sc_fifo;
mod communication_sc_mutex;
mod communication_sc_prim_channel;
mod communication_sc_signal;
mod compliance_1666;
mod compliance_1666_reset;
mod kernel_dynamic_processes;
mod kernel_process_control;
mod kernel_reset_signal_is;
mod kernel_sc_event;
mod kernel_sc_sensitive;
mod kernel_sc_start;
mod kernel_sc_stop;
mod table;
mod tlm_multi_sockets;
mod tlm_nb2b_adapter;
mod tlm_p2p;
