"""Reports: JSON-ready dictionaries, figures and run summaries."""
