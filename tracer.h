/*
 * tracer.h - the objects as a tracer tests them: the model's own, for the
 * calling thread, or a helper thread's copies, made when first met
 * (object_adopt in object.c).
 */
#ifndef TRACER_H
#define TRACER_H

#include "ray.h"
#include "rayhdrs.h"

/*
 * Object i as the tracer m tests it: the model's own, or a helper
 * thread's copy, made when first met (object_adopt).
 */
static inline object_t *
tracer_object(model_t *m, int i)
{
	if (m->own == NULL)
		return &m->objv[i];
	return m->own[i] ? &m->own_room[m->own[i] - 1] : object_adopt(m, i);
}

/* Do rays being traced by m leave from object i's hit point? */
static inline int
tracer_live(const model_t *m, int i)
{
	if (m->own == NULL)
		return m->objv[i].live;
	return m->own[i] ? m->own_room[m->own[i] - 1].live : 0;
}

#endif /* TRACER_H */
