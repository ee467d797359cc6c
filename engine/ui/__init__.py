"""What a person sees and types: the trace viewer, pictures and animations, explanations, the
progress line and the interactive shell. Each module is imported only by the commands that use it."""
