"""The Shopfloor services: twin, observer, agent runner, summarizer."""
