/*
 * list.c - a singly linked list that keeps insertion order (the order of
 * the scene file, which tracing depends on).
 */
#include <stdlib.h>

#include "ray.h"
#include "rayhdrs.h"

/* Make an empty list; NULL when out of memory. */
list_t *
list_init(void)
{
	return calloc(1, sizeof(list_t));
}

/* Append item; return -1 when out of memory. */
int
list_add(list_t *list, void *item)
{
	link_t *l = malloc(sizeof(*l));

	if (l == NULL)
		return -1;
	l->next = NULL;
	l->item = item;
	if (list->tail)
		list->tail->next = l;
	else
		list->head = l;
	list->tail = l;
	list->count++;
	return 0;
}

/* Free the list, passing every item to release (when not NULL). */
void
list_free(list_t *list, void (*release)(void *))
{
	link_t *l, *next;

	if (list == NULL)
		return;
	for (l = list->head; l; l = next) {
		next = l->next;
		if (release)
			release(l->item);
		free(l);
	}
	free(list);
}
