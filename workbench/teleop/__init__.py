"""`workbench teleop`: a person demonstrates at a keyboard console; the experiment supplies its keys and operator."""
