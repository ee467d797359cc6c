"""signworld engine: recognition, PMA planning, coalition, simulation, trace and the command line."""
