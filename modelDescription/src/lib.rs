//! Renders modelDescription.xml (FMI 2.0 and 3.0) from the variable table of the FMU crate.
