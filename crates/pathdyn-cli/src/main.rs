//! The `pathdyn` command.
fn main() {
    println!("pathdyn: work in progress");
}
