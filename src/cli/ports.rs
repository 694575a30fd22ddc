//! `wireart ports`: list the serial ports this computer has (`serialport::available_ports`),
//! with their kind (USB with vendor, product and serial number when known), to pick `--port`.
//!
//! Pseudo-terminals are not serial ports to the operating system, so the simulated device of
//! `wireart simulate --serve` (its `/dev/pts/N` path and its `--link` symlink) is not listed:
//! pass the path it prints.

use super::exit::{Exit, WithExit};
use super::Ctx;
use serialport::{SerialPortInfo, SerialPortType};

/// Arguments of `wireart ports`.
#[derive(clap::Args)]
#[command(
    after_help = "The simulated device of `wireart simulate --serve` is a pseudo-terminal, not a serial port: it is not listed; use the path (or --link) it prints."
)]
pub struct Args {}

/// Run `wireart ports`.
pub fn run(_args: Args, ctx: Ctx) -> anyhow::Result<()> {
    let mut ports = serialport::available_ports()
        .map_err(|e| anyhow::anyhow!("cannot list serial ports: {e}"))
        .exit_code(Exit::Device)?;
    ports.sort_by(|a, b| a.port_name.cmp(&b.port_name));
    if ports.is_empty() && !ctx.quiet {
        eprintln!("no serial ports found (a simulated device from `wireart simulate --serve` is not listed: use the path it prints)");
    }
    for p in &ports {
        println!("{}", describe(p));
    }
    Ok(())
}

/// `/dev/ttyUSB0  usb 1a86:7523 USB Serial (CH340) serial 1234`.
fn describe(p: &SerialPortInfo) -> String {
    let kind = match &p.port_type {
        SerialPortType::UsbPort(u) => {
            let mut s = format!("usb {:04x}:{:04x}", u.vid, u.pid);
            for part in [&u.manufacturer, &u.product].into_iter().flatten() {
                s.push(' ');
                s.push_str(part);
            }
            if let Some(sn) = &u.serial_number {
                s.push_str(&format!(" serial {sn}"));
            }
            s
        }
        SerialPortType::PciPort => "pci".into(),
        SerialPortType::BluetoothPort => "bluetooth".into(),
        SerialPortType::Unknown => "serial".into(),
    };
    format!("{:<16} {kind}", p.port_name)
}
