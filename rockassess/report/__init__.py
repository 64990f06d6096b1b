"""Writing results: report.json/.md/.html, junit.xml, the tables, the figures, the glossary, text
made safe for terminals and Markdown, report folders updated in place."""
