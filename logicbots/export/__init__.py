"""Interchange formats written from the Netlist IR or from simulation traces:
BLIF (``blif``) for yosys/berkeley-abc/PyRTL, VCD (``vcd``) for GTKWave."""
