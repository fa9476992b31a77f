//! URDF: `chain_from_urdf_str(xml, source, base, tip)`. The input is
//! `xml`, optionally followed by `\0base` and `\0tip` (an empty name means
//! `None`). A panic, a rejection that does not name the source, an element
//! and a reason, or an accepted chain with non-finite numbers, is a crash.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pathdyn_core::robot::urdf::chain_from_urdf_str;

const SOURCE: &str = "fuzz-input.urdf";

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut parts = text.splitn(3, '\0');
    let xml = parts.next().unwrap_or("");
    let name = |s: Option<&str>| s.filter(|s| !s.is_empty()).map(str::to_string);
    let (base, tip) = (name(parts.next()), name(parts.next()));
    match chain_from_urdf_str(xml, SOURCE, base.as_deref(), tip.as_deref()) {
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains(SOURCE), "the message does not name the source: {msg}");
            assert!(!e.element.trim().is_empty(), "no element: {msg}");
            assert!(!e.reason.trim().is_empty(), "no reason: {msg}");
        }
        Ok(chain) => {
            assert_eq!(chain.joints.len(), chain.bodies.len());
            assert_eq!(chain.dof(), chain.joints.len());
            for (j, b) in chain.joints.iter().zip(&chain.bodies) {
                assert!(j.axis.iter().all(|x| x.is_finite()), "axis of {}: {:?}", j.name, j.axis);
                assert!(j.origin.translation.vector.iter().all(|x| x.is_finite()), "origin of {}", j.name);
                assert!(j.origin.rotation.coords.iter().all(|x| x.is_finite()), "rotation of {}", j.name);
                assert!(b.mass.is_finite() && b.mass >= 0.0, "mass behind {}: {}", j.name, b.mass);
                assert!(b.com.iter().all(|x| x.is_finite()), "com behind {}", j.name);
                assert!(b.inertia_com.iter().all(|x| x.is_finite()), "inertia behind {}", j.name);
            }
            assert!(chain.tip.translation.vector.iter().all(|x| x.is_finite()), "tip placement");
        }
    }
});
