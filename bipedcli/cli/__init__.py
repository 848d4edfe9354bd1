"""The console command biped (typer): parses options, calls runs and experiments, prints one line per error."""
